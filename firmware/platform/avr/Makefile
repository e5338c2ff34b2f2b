# The Arduino AVR firmware, built with Debian's avr-gcc/avr-libc (no Arduino core, no PlatformIO):
#
#   make -f firmware/platform/avr/Makefile MCU=atmega2560     the board firmware (Mega 2560)
#   make -f firmware/platform/avr/Makefile MCU=atmega328p     the same for Uno/Nano (refused in one line when over budget)
#   make -f firmware/platform/avr/Makefile board-if-fits MCU=... the same, a program over budget skipped
#   make -f firmware/platform/avr/Makefile bench MCU=...      the estimator benchmark firmware
#   make -f firmware/platform/avr/Makefile sim                the simulator harness (tests/avr/sim)
#
# Run from the repository root. The MAVLink C headers are the ones the native CMake tree generates
# (mavgen from pymavlink's definitions and firmware/protocol/strapdown.xml), never committed: this
# Makefile asks that tree to generate them (target strapdown_mavlink_generated).

MCU      ?= atmega2560
# Extra -D for a variant (give it its own OUT), e.g. DEFS=-DSTRAPDOWN_AVR_RATE_HZ=100
DEFS     ?=
F_CPU    ?= 16000000UL
PYTHON   ?= .venv/bin/python
NATIVE   ?= build/native
OUT      ?= build/avr/$(MCU)
CXX      := avr-g++
EIGEN    := $(shell $(PYTHON) -m cmeel cmake 2>/dev/null)/include/eigen3
MAVLINK  := $(NATIVE)/firmware/protocol/generated/c
MAVLINK_H := $(MAVLINK)/strapdown/mavlink.h
RECEIVE_CRCS := build/avr/mavlink_receive_crcs.h

# Per board (README "Arduino AVR"): the estimators it carries (firmware/app/estimators/<choice>),
# the serial rings, the default estimator rate (SD_RATE_HZ's default, arduino_avr_board.cpp), and
# its budgets: the flash a bootloader leaves (Arduino's boards.txt upload.maximum_size), the RAM,
# and the stack the simulator measured on that chip's deepest paths (tests/avr: a parameter list,
# a save, a refused set; the test fails when it measures more). The link fails, in one line, when
# flash > FLASH_BUDGET or static RAM + STACK_RESERVE + 64 B > RAM_SIZE.
#   ATmega1284P (16 KB of RAM): both estimators.
#   ATmega2560 (Mega, 8 KB): both estimators (AQUA-KF by default), since the constant tables moved
#   to flash and the frames stopped going through mavlink_message_t.
#   ATmega328P (Uno/Nano, 2 KB, Optiboot's 512 B of flash kept): the MEKF, in the lean variant
#   firmware/app/estimators/mekf.
ifeq ($(MCU),atmega1284p)
ESTIMATORS ?= all
RINGS      := -DSTRAPDOWN_UART_RX_SIZE=128 -DSTRAPDOWN_UART_TX_SIZE=256
RATE_HZ    ?= 25
FLASH_BUDGET := 130048
RAM_SIZE   := 16384
STACK_RESERVE ?= 2030
else ifeq ($(MCU),atmega328p)
ESTIMATORS ?= mekf
RINGS      := -DSTRAPDOWN_UART_RX_SIZE=64 -DSTRAPDOWN_UART_TX_SIZE=64
# Eigen's fixed-size expressions as loops, not unrolled: 762 B less flash (46,876 -> 46,114 B),
# and the MEKF's update no slower (make bench-avr's 328P program: 94,049 -> 93,703 cycles).
CHIP_DEFS  := -DEIGEN_UNROLLING_LIMIT=0
# The application's objects (not the core's: OPT below) with X kept a plain pointer register, and
# without the loop optimisations that trade code for speed (induction variables, hoisted
# invariants): 228 B less flash (40,906 -> 40,678 B), on code that runs once per sample or message.
APP_OPT    := -mstrict-X -fno-tree-loop-optimize -fno-move-loop-invariants
# The core's objects (the estimators) with X a plain pointer register too, invariants not hoisted
# out of loops, wide (32-bit) values not split into their bytes' registers, loops not given
# canonical induction variables, less inlining, no partial-redundancy elimination and no
# dominator-tree optimisations (jump threading: duplicated paths), but with the tree loop
# optimisations APP_OPT turns off (without them the core is 666 B larger): 616 B less flash
# (36,768 -> 36,280 B with the first four, 35,448 -> 35,310 B with the last three), and the 328P's
# MEKF update no slower (make bench-avr's program: 92,700 -> 92,325 cycles with the first four,
# 92,914 -> 92,829 with the last three). The Mega's core keeps the defaults (its MEKF has
# ~3,400 cycles to spare). platformio.ini's environments name the same per-object flags
# (custom_app_only_flags, custom_core_flags), which pio_prebuild.py applies to the core's objects.
CORE_OPT   := -mstrict-X -fno-move-loop-invariants -fno-split-wide-types -fno-tree-loop-ivcanon -finline-limit=20 -fno-tree-pre \
              -fno-tree-dominator-opts
# 50 Hz: the whole application keeps 117 Hz with the MPU-6050 and 106 Hz with the MPU-9250 (make
# bench-avr's app_max_rate_hz, the sensor at 200 Hz): the MEKF's 9D update is ~90,000 cycles
# (95,000 at rest, 99,300 at most) against 6D's ~79,000, which leaves 100 Hz little room for the
# link in 9D; 50 Hz keeps both with the CPU half free; SD_RATE_HZ changes it (stored in the EEPROM).
RATE_HZ    ?= 50
FLASH_BUDGET := 32256
RAM_SIZE   := 2048
# Measured on the ATmega2560 running the Uno's configuration (ESTIMATORS=mekf SIGNING=none EXTRAS=minimal
# with the 328P's RINGS, CHIP_DEFS, APP_OPT and RATE_HZ, OUT=...,
# then bench_avr.py's deepest_stack: a parameter list, refused sets, a save): 554 B, a UART
# interrupt on top of a refused PARAM_SET's STATUSTEXT or of the MEKF's update (538 and 535 B
# without it), when the receive interrupt was the compiler's (9 registers pushed). In assembly
# (avr_uart_link.cpp, avr_clock.cpp: 5 pushes at most) it is 4 bytes less: 550 B (measured with
# it: a 541 B peak, 538 B on the paths without an interrupt). It was 1441 B on unofit's branch
# (cadfc94) and 754 B before the application's cuts of issue 14, read with the simulator's SP trace
# corrected (a half-written SP is no reading: tests/avr/sim). With the flash cuts of 2026-12-23
# (estimator frames split out of line, handleMessage kept out of line, the APP_OPT flags, the
# CHIP_DEFS given too) it measured 562 B on ca7f851 and 552 B twice on 3747dbf: the reserve is the
# highest. The 328P's return addresses are 2 bytes, not 3, so its own is less: its ELF runs in the
# tests while only its flash is over (the simulated flash enlarged, tests/support/avr_sim.py), and
# on 932663d it measured 436 B (a parameter list, a set, a refused set, a save; the Mega running its
# configuration 443-445 B). The reserve stays the highest reading until the ELF fits the chip.
STACK_RESERVE ?= 562
# The faster multiplication only (soft_float_multiply.S, 182 B: the 9D MEKF update 99,806 ->
# 90,109 cycles, its longest at rest 109,873 -> 99,333); the faster addition (258 B more: 84,443,
# longest 93,342) does not fit beside it (32,500 B of flash, 244 B over).
SOFT_FLOAT_LINK := -Wl,--wrap=__mulsf3
else
ESTIMATORS ?= all
# A transmit ring that holds a sample's default frames (ATTITUDE_QUATERNION, ATTITUDE, HIGHRES_IMU:
# 159 bytes), so that the loop hands them over and computes while the line sends them instead of
# waiting for the line in write(): with 64 bytes it waited ~11,000 cycles per sample (simavr, 100 Hz).
RINGS      := -DSTRAPDOWN_UART_RX_SIZE=64 -DSTRAPDOWN_UART_TX_SIZE=256
# 100 Hz (issue 14): the application keeps more with AQUA-KF, the Mega's default (make bench-avr's
# app_max_rate_hz, the sensor at 200 Hz).
RATE_HZ    ?= 100
FLASH_BUDGET := 253952
RAM_SIZE   := 8192
STACK_RESERVE ?= 1789
endif
BOARD_DEFS := $(RINGS) $(CHIP_DEFS) -DSTRAPDOWN_AVR_RATE_HZ=$(RATE_HZ)

# Message signing (firmware/app/signing/<choice>): not on the ATmega328P, whose flash and RAM do
# not hold its SHA-256 beside the application (its one link is USB serial).
SIGNING ?= $(if $(filter atmega328p,$(MCU)),none,mavlink)
# Without it, the parser's signature check is left out of MAVLink's library too (its configuration
# macro; frames are signed by app/message_signing.cpp only, which such a build never calls).
SIGNING_DEFS := $(if $(filter none,$(SIGNING)),-DMAVLINK_NO_SIGNATURE_CHECK)

# What the application answers beyond the set every board keeps (firmware/app/extras/<choice>):
# the ATmega328P leaves out what only stock ground stations' extras use (minimal/left_out.txt).
EXTRAS ?= $(if $(filter atmega328p,$(MCU)),minimal,full)

# The shim of the few std headers Eigen and the core include (avr-libc has no C++ library) and
# Eigen itself come in with -I, not -isystem: avr-gcc wraps system headers in extern "C".
# Eigen with a 16-bit int: its static assertions on type sizes are about code the firmware never
# instantiates (half/bfloat16 helpers), and so are the warnings it gives under avr-gcc 5. Warnings
# are errors in our own files only (the compile rule below), as in the native build.
# -fconserve-stack: 140 bytes less stack on the deepest path.
# -mcall-prologues: functions save and restore their registers through libgcc's shared
# __prologue_saves__/__epilogue_restores__ instead of each its own pushes and pops; -mrelax: the
# linker shortens calls and jumps within reach (rcall/rjmp). Together 5,148 B less flash on the
# ATmega328P's board firmware (69,228 -> 64,080 B of text). The call prologues alone cost the Mega's
# estimator update 0.9 % (AQUA-KF 109,038 -> 109,971 cycles) and 0.3 % (MEKF 112,605 -> 112,980);
# with the relaxed calls the update is faster than without either: 108,054 and 111,030 cycles (make
# bench-avr's bench programs), so the core is not exempted.
CPPFLAGS := -DF_CPU=$(F_CPU) -DNDEBUG -DEIGEN_NO_MALLOC -DEIGEN_NO_IO -DEIGEN_NO_STATIC_ASSERT \
            -DEIGEN_DONT_VECTORIZE -DEIGEN_DONT_PARALLELIZE -DEIGEN_HAS_CXX11_ATOMIC=0 -DEIGEN_MAX_ALIGN_BYTES=0 \
            -DMAVLINK_COMM_NUM_BUFFERS=1 -DMAVLINK_SEPARATE_HELPERS -include $(RECEIVE_CRCS) -include firmware/platform/avr/mavlink_crc.h $(BOARD_DEFS) $(SIGNING_DEFS) $(DEFS) \
            -Ifirmware/platform/avr/std_shim -I$(EIGEN) -Ifirmware -Ifirmware/core/read_only/flash -Ifirmware/app/estimators/$(ESTIMATORS) -Ifirmware/app/radio/wired -Ifirmware/app/in_use/none -Ifirmware/app/read_only/flash -Ifirmware/app/signing/$(SIGNING) -Ifirmware/app/extras/$(EXTRAS) -I$(MAVLINK)
CXXFLAGS := -mmcu=$(MCU) -std=gnu++17 -Os -fno-exceptions -fno-rtti -fno-threadsafe-statics \
            -ffunction-sections -fdata-sections -fconserve-stack -mcall-prologues -mrelax -Wall -Wextra -Wno-overflow -Wno-shift-count-overflow
LDFLAGS  := -mmcu=$(MCU) -Wl,--gc-sections
# Link-time optimisation of everything but the estimator core: on the Mega it takes 70 bytes off
# the deepest stack (a signed, refused PARAM_SET: 2212 instead of 2281 bytes) and 3 KB of flash;
# the core stays out of it, where it made the AQUA-KF update 6 % slower (measured).
OPT      ?= -flto $(APP_OPT)
LDFLAGS  += $(CXXFLAGS) $(OPT)
# MEASURE_ONLY=1: link even when the program does not fit (the linker's region sizes raised), only
# to measure how far over it is; such an ELF must never be flashed or simulated.
RAISED_REGIONS := -Wl,--defsym=__TEXT_REGION_LENGTH__=0x40000 -Wl,--defsym=__DATA_REGION_LENGTH__=0x10000
ifeq ($(MEASURE_ONLY),1)
LDFLAGS  += $(RAISED_REGIONS)
OUT      := build/avr/$(MCU)-measure-only
endif
$(OUT)/obj/firmware/core/%.o: OPT := $(CORE_OPT)

# The I²C IMU drivers a board may choose between (arduino_avr_board.cpp): the MPU-6050 (6D), and the
# MPU-9250 as the MPU-6050's registers plus its AK8963 magnetometer (9D). What the board does not
# use costs nothing: --gc-sections drops it.
DRIVERS  := firmware/drivers/mpu6050.cpp firmware/drivers/ak8963.cpp firmware/drivers/invensense_model.cpp
PORTABLE := $(wildcard firmware/core/*.cpp) $(DRIVERS) $(wildcard firmware/app/*.cpp) \
            $(wildcard firmware/protocol/*.cpp)
# The soft-float routines the estimators' arithmetic calls most, faster than avr-libc's on their
# common path (soft_float_*.S: avr-libc's own for every other case), in through the linker's
# --wrap: every call of the routine goes to __wrap_<name>, avr-libc's stays __real_<name>.
SOFT_FLOAT := $(wildcard firmware/platform/avr/soft_float_*.S)
# Which of them a chip links is its block's SOFT_FLOAT_LINK above (by default all of them); the
# others' sections are dropped (--gc-sections).
SOFT_FLOAT_ALL := -Wl,--wrap=__mulsf3 -Wl,--wrap=__addsf3 -Wl,--wrap=__subsf3
SOFT_FLOAT_LINK ?= $(SOFT_FLOAT_ALL)
LDFLAGS  += $(SOFT_FLOAT_LINK)
PLATFORM := $(wildcard firmware/platform/avr/*.cpp) $(SOFT_FLOAT)
BOARD_SRC := $(PORTABLE) $(PLATFORM) firmware/main/arduino_avr_board.cpp
BENCH_SRC := $(wildcard firmware/core/*.cpp) firmware/platform/avr/avr_clock.cpp firmware/platform/avr/avr_uart_link.cpp \
             firmware/platform/avr/cxx_runtime.cpp $(SOFT_FLOAT) firmware/main/arduino_avr_bench.cpp

obj = $(patsubst %.S,$(OUT)/obj/%.o,$(patsubst %.cpp,$(OUT)/obj/%.o,$(1)))

SIM      := build/avr/avr-board-sim

.PHONY: board board-if-fits bench sim soft-float-check
.DEFAULT_GOAL := board
# `make -f firmware/platform/avr/Makefile print-CXXFLAGS`: a variable's value, for the test that
# platformio.ini's [avr] environments build the same sources with the same flags
# (tests/avr/test_avr_build_agreement.py).
print-%:
	@echo $($*)
sim: $(SIM)
# The simulator harness of the tests (tests/avr/sim): a host program on libsimavr.
$(SIM): tests/avr/sim/avr_board_sim.c
	@mkdir -p $(dir $@)
	cc -O2 -Wall -Wextra -Werror $$(pkg-config --cflags simavr) $< -o $@ $$(pkg-config --libs simavr) -lelf -lm
board: $(OUT)/strapdown-board.elf
# The estimator benchmark programs (each estimator alone, whatever the board build carries: the
# bench reports every estimator on every chip, 6D and 9D).
BENCH_VARIANTS := aqua-kf mekf aqua-kf-9d mekf-9d
bench: $(foreach v,$(BENCH_VARIANTS),$(OUT)/strapdown-bench-$(v).elf)

$(MAVLINK_H):
	@test -n "$(findstring include,$(EIGEN))" && test -d "$(EIGEN)" || { echo "avr: Eigen not found through $(PYTHON) -m cmeel (hint: make setup)"; exit 1; }
	cmake -S . -B $(NATIVE) -DPython_EXECUTABLE=$(abspath $(PYTHON)) >/dev/null
	cmake --build $(NATIVE) --target strapdown_mavlink_generated >/dev/null

# One MAVLink channel (USB serial), only the received messages' table (receive_crcs.py), and one
# copy of the MAVLink helpers (mavlink_helpers.cpp).
$(RECEIVE_CRCS): $(MAVLINK_H) firmware/platform/avr/receive_crcs.py
	@mkdir -p $(dir $@)
	$(PYTHON) firmware/platform/avr/receive_crcs.py $(MAVLINK)/strapdown/strapdown.h $@

$(OUT)/obj/%.o: %.cpp $(MAVLINK_H) $(RECEIVE_CRCS) firmware/platform/avr/mavlink_crc.h firmware/platform/avr/Makefile
	@mkdir -p $(dir $@)
	@$(CXX) $(CPPFLAGS) $(CXXFLAGS) $(OPT) -MMD -MP -c $< -o $@ 2> $@.log || { cat $@.log; exit 1; }
	@if grep -E "^firmware/[^ ]+:[0-9]+:[0-9]+: warning" $@.log; then rm -f $@; exit 1; fi
	@echo "avr-g++ $(MCU) $<"

$(OUT)/obj/%.o: %.S firmware/platform/avr/Makefile
	@mkdir -p $(dir $@)
	@avr-gcc -mmcu=$(MCU) -c $< -o $@
	@echo "avr-gcc $(MCU) $<"

# Linked, sized, and checked for the heap (nothing may pull malloc in) and against the chip's
# budgets. The link itself runs with the regions raised, so that a program too large is measured
# and refused in one line (the reason also in $(OUT)/over-budget.txt, for `board-if-fits` and the
# tests' skip) instead of the linker's overflow errors; the region lengths only decide whether
# the linker complains, not where anything goes, so a program within budget is the same ELF.
# The budgets the link is checked against, kept in a file rewritten only when they change: a budget
# given on the command line (STACK_RESERVE=..., MEASURE_ONLY=1) checks an up-to-date program again.
BUDGETS_FILE := $(OUT)/budgets.txt
BUDGETS      := flash $(FLASH_BUDGET) ram $(RAM_SIZE) stack $(STACK_RESERVE) measure-only $(MEASURE_ONLY)
$(shell mkdir -p $(OUT) && { test "$$(cat $(BUDGETS_FILE) 2>/dev/null)" = "$(BUDGETS)" || echo "$(BUDGETS)" > $(BUDGETS_FILE); })
$(OUT)/strapdown-board.elf: $(call obj,$(BOARD_SRC)) $(BUDGETS_FILE)
	@rm -f $@ $(OUT)/over-budget.txt
	$(CXX) $(LDFLAGS) $(RAISED_REGIONS) $(filter %.o,$^) -o $(OUT)/strapdown-board.unchecked.elf -lm
	@! avr-nm $(OUT)/strapdown-board.unchecked.elf | grep -qwE "malloc|free" || { echo "avr: $@ links the heap (malloc/free)"; exit 1; }
	@set -- $$(avr-size $(OUT)/strapdown-board.unchecked.elf | awk 'NR == 2 { print $$1 + $$2, $$2 + $$3 }'); \
	 flash=$$1; ram=$$2; why=""; \
	 [ $$flash -le $(FLASH_BUDGET) ] || why="flash $$flash B > $(FLASH_BUDGET) B"; \
	 [ $$((ram + $(STACK_RESERVE) + 64)) -le $(RAM_SIZE) ] || \
	   why="$${why:+$$why, }static RAM $$ram B + stack $(STACK_RESERVE) B + 64 B > $(RAM_SIZE) B"; \
	 if [ -n "$$why" ] && [ "$(MEASURE_ONLY)" != 1 ]; then \
	   echo "$$why" > $(OUT)/over-budget.txt; \
	   echo "avr: $(MCU) board firmware does not fit: $$why (measured: $(OUT)/strapdown-board.unchecked.elf)"; exit 1; \
	 fi
	@mv $(OUT)/strapdown-board.unchecked.elf $@
	avr-size $@
# `make avr` (top Makefile): builds every chip's board firmware; a program over budget (a variant
# built with more, or a change that outgrows its chip) is skipped with its one-line reason
# (kept in over-budget.txt, which the tests show as their skip reason); a compile error still fails.
board-if-fits:
	@rm -f $(OUT)/over-budget.txt
	@$(MAKE) --no-print-directory -f $(firstword $(MAKEFILE_LIST)) board || \
	 { test -s $(OUT)/over-budget.txt && echo "avr: $(MCU) skipped (its tests skip with this reason)"; }
# Each benchmark variant compiles the program with its own defines into its own object:
# -mekf the MEKF (else AQUA-KF), -9d a field with each sample (else 6D).
bench_defines = $(if $(findstring mekf,$(1)),-DSTRAPDOWN_BENCH_MEKF=1) $(if $(findstring 9d,$(1)),-DSTRAPDOWN_BENCH_9D=1)
$(OUT)/obj/bench-%/arduino_avr_bench.o: firmware/main/arduino_avr_bench.cpp $(MAVLINK_H) $(RECEIVE_CRCS) firmware/platform/avr/Makefile
	@mkdir -p $(dir $@)
	@$(CXX) $(CPPFLAGS) $(call bench_defines,$*) $(CXXFLAGS) $(OPT) -MMD -MP -c $< -o $@ 2> $@.log || { cat $@.log; exit 1; }
	@if grep -E "^firmware/[^ ]+:[0-9]+:[0-9]+: warning" $@.log; then rm -f $@; exit 1; fi
$(OUT)/strapdown-bench-%.elf: $(call obj,$(filter-out firmware/main/arduino_avr_bench.cpp,$(BENCH_SRC))) $(OUT)/obj/bench-%/arduino_avr_bench.o
	$(CXX) $(LDFLAGS) $^ -o $@ -lm
	@! avr-nm $@ | grep -qwE "malloc|free" || { echo "avr: $@ links the heap (malloc/free)"; rm -f $@; exit 1; }
	avr-size $@

# The check of the soft-float routines (tests/platform/avr/soft_float_check.cpp, run by
# tests/platform/avr/test_soft_float.py): every routine of soft_float_*.S (SOFT_FLOAT_ALL, on every
# chip, whichever its board links: the Uno's board links the multiplication only), against
# avr-libc's own and against the host's IEEE arithmetic; the test fails when a routine
# SOFT_FLOAT_ALL or a board links goes unchecked.
# A million pairs on the ATmega328P, the chip whose budgets the routines are for; a tenth of that on
# the others, the same code on a core with 3-byte return addresses.
SOFT_FLOAT_CHECK_PAIRS := $(if $(filter atmega328p,$(MCU)),1000000,100000)
soft-float-check: $(OUT)/soft-float-check.elf
$(OUT)/obj/soft-float-check/soft_float_check.o: tests/platform/avr/soft_float_check.cpp $(MAVLINK_H) $(RECEIVE_CRCS) firmware/platform/avr/Makefile
	@mkdir -p $(dir $@)
	@$(CXX) $(CPPFLAGS) -DSTRAPDOWN_CHECK_PAIRS=$(SOFT_FLOAT_CHECK_PAIRS)UL $(CXXFLAGS) $(OPT) -MMD -MP -c $< -o $@ 2> $@.log || { cat $@.log; exit 1; }
	@if grep -E "^(firmware|tests)/[^ ]+:[0-9]+:[0-9]+: warning" $@.log; then rm -f $@; exit 1; fi
	@echo "avr-g++ $(MCU) $<"
$(OUT)/soft-float-check.elf: $(call obj,$(SOFT_FLOAT) firmware/platform/avr/avr_clock.cpp firmware/platform/avr/avr_uart_link.cpp \
                             firmware/platform/avr/cxx_runtime.cpp) $(OUT)/obj/soft-float-check/soft_float_check.o
	$(CXX) $(filter-out $(SOFT_FLOAT_LINK),$(LDFLAGS)) $(SOFT_FLOAT_ALL) $^ -o $@ -lm
	avr-size $@

-include $(shell find $(OUT)/obj -name "*.d" 2>/dev/null)
