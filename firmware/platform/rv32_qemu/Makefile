# The estimator benchmark for an ESP32-C3-class core (RV32IMC, ilp32: no FPU, float in software),
# with Debian's gcc-riscv64-unknown-elf and picolibc-riscv64-unknown-elf, to run in QEMU
# (qemu-system-riscv32 -machine virt, semihosting for its files and output), and the same source
# built natively for the attitude it is compared with (tests/bench/rv32_bench.py):
#
#   make -f firmware/platform/rv32_qemu/Makefile       build/rv32/rv32-estimator-bench.elf and build/rv32/native-estimator-bench
#
# Run from the repository root. picolibc's fopen takes its FILE from the heap: that is the
# benchmark's file I/O; the estimator core itself is checked to call no allocator. -Os, as Arduino-ESP32 builds sketches. Debian's toolchain ships no
# rv32imc multilib: GCC links the rv32im one (libgcc's soft-float routines, picolibc's libm) —
# the same instructions without the compressed encodings, which change code size, not the count
# of instructions retired.

PYTHON   ?= .venv/bin/python
OUT      ?= build/rv32
CXX      := riscv64-unknown-elf-g++
EIGEN    := $(shell $(PYTHON) -m cmeel cmake 2>/dev/null)/include/eigen3
ARCH     := -march=rv32imc -mabi=ilp32
DEFS     := -DNDEBUG -DEIGEN_NO_MALLOC -DEIGEN_NO_IO -DEIGEN_DONT_VECTORIZE -DEIGEN_DONT_PARALLELIZE \
            -DEIGEN_HAS_CXX11_ATOMIC=0 -DEIGEN_MAX_ALIGN_BYTES=0
# The RV32 <cmath> first (float routines), then the AVR shim's other std headers; -I, not -isystem.
RV32_INC := -Ifirmware/platform/rv32_qemu/std_shim -Ifirmware/platform/avr/std_shim -I$(EIGEN) -Ifirmware -Ifirmware/core/read_only/ram \
            -Ifirmware/platform/rv32_qemu/counter/rv32
CXXFLAGS := -std=gnu++17 -Os -fno-exceptions -fno-rtti -fno-threadsafe-statics -ffunction-sections -fdata-sections \
            -Wall -Wextra -Wno-strict-aliasing
# QEMU virt: RAM from 0x80000000, where -bios none starts the ELF's entry (picolibc.ld, crt0-semihost).
LDFLAGS  := $(ARCH) --specs=picolibc.specs --oslib=semihost -nostartfiles \
            /usr/lib/picolibc/riscv64-unknown-elf/lib/rv32im/ilp32/crt0-semihost.o \
            -Wl,--defsym=__flash=0x80000000 -Wl,--defsym=__flash_size=0x400000 \
            -Wl,--defsym=__ram=0x80400000 -Wl,--defsym=__ram_size=0x400000 -Wl,--gc-sections
SRC      := $(wildcard firmware/core/*.cpp) firmware/main/rv32_estimator_bench.cpp

.PHONY: all
all: $(OUT)/rv32-estimator-bench.elf $(OUT)/native-estimator-bench

$(OUT)/rv32/%.o: %.cpp firmware/platform/rv32_qemu/Makefile
	@mkdir -p $(dir $@)
	@test -d "$(EIGEN)" || { echo "rv32: Eigen not found through $(PYTHON) -m cmeel (hint: make setup)"; exit 1; }
	$(CXX) $(ARCH) --specs=picolibc.specs $(DEFS) $(RV32_INC) $(CXXFLAGS) -MMD -MP -c $< -o $@

$(OUT)/rv32-estimator-bench.elf: $(patsubst %.cpp,$(OUT)/rv32/%.o,$(SRC))
	riscv64-unknown-elf-gcc $^ $(LDFLAGS) -o $@ -lm
	@! riscv64-unknown-elf-nm -u $(filter $(OUT)/rv32/firmware/core/%,$^) | grep -qwE "malloc|free" || { echo "rv32: the estimator core calls the heap"; rm -f $@; exit 1; }

# The reference: the same sources and flags on the host, float on the host's FPU (SSE: no FMA
# unless asked for, as on the soft-float target).
$(OUT)/native-estimator-bench: $(SRC) firmware/platform/rv32_qemu/Makefile
	@mkdir -p $(dir $@)
	g++ $(DEFS) -I$(EIGEN) -Ifirmware -Ifirmware/core/read_only/ram -Ifirmware/platform/rv32_qemu/counter/native $(CXXFLAGS) $(SRC) -o $@

-include $(shell find $(OUT)/rv32 -name "*.d" 2>/dev/null)
