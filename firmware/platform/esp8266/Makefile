# The portable core and application compiled for the ESP8266's core (Xtensa lx106) with Debian's
# xtensa-lx106-elf-g++ (gcc 12) and picolibc, warnings as errors: the check that what env:d1_mini
# builds with PlatformIO (which cannot run here) compiles for this core at all, and its sizes.
#
#   make -f firmware/platform/esp8266/Makefile          the objects: build/lx106/obj/...
#   make -f firmware/platform/esp8266/Makefile sizes    their code and static data, one JSON line per part
#
# Run from the repository root. Debian's picolibc has no C++ library: the few std headers Eigen and
# the core and the comms rings include come from the AVR build's shim (firmware/platform/avr/std_shim,
# <atomic> on GCC's __atomic builtins); the ESP8266 glue needs the esp8266 core's
# headers and is type-checked against their excerpts instead (tests/esp8266/). Nothing is linked:
# Debian's lx106 libgcc has no soft-float routines (the chip's ROM has them).
PYTHON   ?= .venv/bin/python
NATIVE   ?= build/native
OUT      ?= build/lx106
CXX      := xtensa-lx106-elf-g++
SIZE     := xtensa-lx106-elf-size
SPECS    := /usr/lib/xtensa-lx106-elf/picolibc.specs
EIGEN    := $(shell $(PYTHON) -m cmeel cmake 2>/dev/null)/include/eigen3
MAVLINK  := $(NATIVE)/firmware/protocol/generated/c
MAVLINK_H := $(MAVLINK)/strapdown/mavlink.h

# The esp8266 core's own flags for its C++ (platform.txt: -mlongcalls -mtext-section-literals,
# sections per function), our language settings, both estimators and the in-use calibrations (80 KB
# of RAM has room) and the radio settings of a board with WiFi.
CPPFLAGS := -DNDEBUG -DEIGEN_NO_MALLOC -DEIGEN_NO_IO -DEIGEN_NO_STATIC_ASSERT -DEIGEN_DONT_VECTORIZE \
            -DEIGEN_DONT_PARALLELIZE -DEIGEN_HAS_CXX11_ATOMIC=0 -DEIGEN_MAX_ALIGN_BYTES=0 \
            -Ifirmware/platform/avr/std_shim -I$(EIGEN) -Ifirmware -Ifirmware/core/read_only/ram -Ifirmware/app/estimators/all \
            -Ifirmware/app/radio/wireless -Ifirmware/app/in_use/full -Ifirmware/app/read_only/ram -Ifirmware/app/signing/mavlink -Ifirmware/app/extras/full -I$(MAVLINK)
CXXFLAGS := --specs=$(SPECS) -std=gnu++17 -Os -mlongcalls -mtext-section-literals -fno-exceptions -fno-rtti \
            -fno-threadsafe-statics -ffunction-sections -fdata-sections -Wall -Wextra -Wno-overflow

PARTS    := core drivers app protocol comms
SRC_core := $(wildcard firmware/core/*.cpp)
SRC_drivers := $(wildcard firmware/drivers/*.cpp)
SRC_app  := $(wildcard firmware/app/*.cpp)
SRC_protocol := $(wildcard firmware/protocol/*.cpp)
SRC_comms := $(wildcard firmware/comms/*.cpp)
obj = $(patsubst %.cpp,$(OUT)/obj/%.o,$(1))
OBJS     := $(foreach p,$(PARTS),$(call obj,$(SRC_$(p))))

.PHONY: all sizes
all: $(OBJS)

sizes: $(OBJS)
	@$(PYTHON) firmware/platform/esp8266/lx106_sizes.py $(foreach p,$(PARTS),$(p)=$(subst $() ,$(comma),$(call obj,$(SRC_$(p)))))
comma := ,

$(MAVLINK_H):
	@test -n "$(findstring include,$(EIGEN))" && test -d "$(EIGEN)" || { echo "lx106: Eigen not found through $(PYTHON) -m cmeel (hint: make setup)"; exit 1; }
	cmake -S . -B $(NATIVE) -DPython_EXECUTABLE=$(abspath $(PYTHON)) >/dev/null
	cmake --build $(NATIVE) --target strapdown_mavlink_generated >/dev/null

# Warnings are errors in our own files (Eigen's and mavgen's headers come in with -I, as in the
# AVR build, so their warnings are told apart by path).
$(OUT)/obj/%.o: %.cpp $(MAVLINK_H) firmware/platform/esp8266/Makefile
	@mkdir -p $(dir $@)
	@$(CXX) $(CPPFLAGS) $(CXXFLAGS) -MMD -MP -c $< -o $@ 2> $@.log || { cat $@.log; exit 1; }
	@if grep -E "^firmware/[^ ]+:[0-9]+:[0-9]+: warning" $@.log; then rm -f $@; exit 1; fi
	@echo "xtensa-lx106-elf-g++ $<"

-include $(shell find $(OUT)/obj -name "*.d" 2>/dev/null)
