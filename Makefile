# Strapdown: every build, test and benchmark entry point. `make test` works on a fresh Debian
# machine: it installs what is missing (system packages with apt, Python packages in .venv).
#
#   make run     the main job: the live window on the virtual board (strapdown demo)
#   make test    install what is missing, then every test (ctest + pytest, the AVR firmware on simavr too)
#   make bench   every benchmark, one JSON object per line
#   make avr       the Arduino AVR firmware (avr-gcc, no PlatformIO): build/avr/<mcu>/*.elf
#   make test-avr  the AVR firmware on simavr against the host app (installs avr-gcc, simavr)
#   make bench-avr cycles per estimator update, flash, RAM and stack on the AVR, one JSON line per chip and estimator
#   make bench-rv32 instructions per estimator update on RV32IMC (the ESP32-C3's core) in QEMU
#   make test-pi   the Linux board for arm64/armhf under qemu-user; make lx106: the ESP8266 compile (below)

VENV      ?= .venv
PY        := $(VENV)/bin/python
NATIVE    := build/native
# What PyQt5's wheels and pyqtgraph's 3D view need from the system, and Xvfb for the GUI tests.
QT_PKGS   := xvfb xauth libgl1 libegl1 libgl1-mesa-dri libxkbcommon-x11-0 libxcb-icccm4 libxcb-image0 \
             libxcb-keysyms1 libxcb-randr0 libxcb-render-util0 libxcb-shape0 libxcb-xfixes0 libxcb-xinerama0 \
             libxcb-xkb1 libxcb-cursor0 libfontconfig1 libdbus-1-3 libglib2.0-0
# python3-dev: the headers the nanobind binding compiles against. Defined after QT_PKGS, which `:=`
# expands at once.
APT_PKGS  := cmake g++ make doctest-dev python3-venv python3-dev $(QT_PKGS)
AVR_APT_PKGS := gcc-avr avr-libc binutils-avr simavr libsimavr-dev libelf-dev pkg-config
# The estimator on an ESP32-C3-class core (RV32IMC) in QEMU: tests/platform/rv32_qemu, tests/bench/rv32_bench.py.
RV32_APT_PKGS := gcc-riscv64-unknown-elf picolibc-riscv64-unknown-elf qemu-system-misc
AVR_MAKE  = $(MAKE) --no-print-directory -f firmware/platform/avr/Makefile PYTHON=$(abspath $(PY)) NATIVE=$(NATIVE)
# NO_SETUP=1: use an existing $(VENV) as it is (a worktree sharing another checkout's venv).
PY_SETUP  = $(if $(NO_SETUP),,python-env)
CORE_SRC  := $(wildcard firmware/*/*) $(wildcard firmware/platform/*/*) $(wildcard firmware/app/estimators/*/*) $(wildcard host/binding/*) CMakeLists.txt \
             $(wildcard cmake/*) pyproject.toml $(shell find host/strapdown calibration -name "*.py")

.PHONY: all setup system-packages python-env test test-native test-python run bench clean avr avr-packages test-avr bench-avr \
        rv32-packages bench-rv32

all: test

setup: system-packages python-env

system-packages avr-packages rv32-packages:
	@missing=""; for p in $(if $(filter avr-packages,$@),$(AVR_APT_PKGS),$(if $(filter rv32-packages,$@),$(RV32_APT_PKGS),$(APT_PKGS))); do dpkg -s $$p >/dev/null 2>&1 || missing="$$missing $$p"; done; \
	if [ -n "$$missing" ]; then \
	  echo "installing system packages:$$missing" >&2; \
	  if [ "$$(id -u)" = 0 ]; then SUDO=""; else SUDO="sudo"; fi; \
	  $$SUDO apt-get update -qq >&2 && DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing >/dev/null \
	    || { echo "strapdown: could not install$$missing (hint: run as root or install them by hand)"; exit 1; }; \
	fi

python-env: $(VENV)/.installed

# Progress goes to stderr, so that `make bench` prints nothing but its JSON lines on stdout.
$(VENV)/.installed: $(CORE_SRC)
	@echo "setting up $(VENV) and building the C++ core's Python binding" >&2
	@test -x $(PY) || python3 -m venv $(VENV) >&2
	@$(PY) -m pip install -q --upgrade pip >&2
	@$(PY) -m pip install -q "scikit-build-core>=0.10" "nanobind>=2.0" "cmeel-eigen>=3.4" "pymavlink>=2.4.40" >&2
	@$(PY) -m pip install -q --no-build-isolation -e ".[test]" >&2
	@# MAVProxy, for tests/host/ground_stations: without its declared extras (vtk, opencv, matplotlib,
	@# quantized-mesh-tile: hundreds of MB for its map and 3D modules, which the tests never load); the
	@# few it needs to run come with the test extras above.
	@$(PY) -m pip install -q --no-deps "MAVProxy>=1.8.75" >&2
	@touch $@

# The AVR firmware is built (avr) before pytest, which runs it on simavr (tests/avr) with the rest;
# pytest also runs the RV32 estimator in QEMU (rv32-packages) and, when ../shared/esp32check is
# beside the clone, the ESP32 type check against the real SDK declarations (tests/esp32).
test: setup test-native avr rv32-packages pi lx106 test-python

test-native: setup
	cmake -S . -B $(NATIVE) -DSTRAPDOWN_BUILD_TESTS=ON -DSTRAPDOWN_WERROR=ON -DCMAKE_BUILD_TYPE=Release \
	  -DCMAKE_CXX_FLAGS_RELEASE=-O2 -DPython_EXECUTABLE=$(abspath $(PY)) >/dev/null
	cmake --build $(NATIVE) -j2
	cd $(NATIVE) && ctest --output-on-failure

test-python: setup
	$(PY) -m pytest

run: setup
	$(VENV)/bin/strapdown demo

bench: setup
	@cmake -S . -B build/bench -DSTRAPDOWN_BUILD_BENCH=ON -DCMAKE_BUILD_TYPE=Release \
	  -DPython_EXECUTABLE=$(abspath $(PY)) >/dev/null && cmake --build build/bench -j2 >/dev/null
	@build/bench/tests/bench/core_throughput
	@build/bench/tests/bench/thermal_hard_iron_bench
	@$(PY) tests/bench/run_all.py
	@$(MAKE) --no-print-directory -s bench-avr
	@$(MAKE) --no-print-directory -s bench-rv32
	@$(MAKE) --no-print-directory -s bench-lx106

# Instructions per estimator update on an ESP32-C3-class core (RV32IMC in QEMU), one line per estimator.
bench-rv32: system-packages rv32-packages $(PY_SETUP)
	@$(PY) tests/bench/rv32_bench.py

# The Arduino AVR firmware: the Mega 2560 board firmware and the estimator benchmarks, and the
# Uno/Nano (ATmega328P) board firmware when it fits its budgets (README, "Arduino AVR"): over them,
# one line says by how much and its tests skip with that reason.
avr: system-packages avr-packages $(PY_SETUP)
	$(AVR_MAKE) -j2 MCU=atmega2560 board bench
	$(AVR_MAKE) -j2 MCU=atmega328p board-if-fits
	$(AVR_MAKE) sim

test-avr: avr
	$(PY) -m pytest tests/avr

bench-avr: system-packages avr-packages $(PY_SETUP)
	@$(AVR_MAKE) -s sim >&2
	@$(PY) tests/avr/bench_avr.py

clean:
	rm -rf build

# Raspberry Pi and ESP8266 (README, "Raspberry Pi" and "ESP8266").
#   make pi       strapdown-linux-board and the i2c-dev fake for x86-64, arm64 and armhf: build/pi/<triplet>
#   make test-pi  those under qemu-user against the host tools (tests/platform/linux/test_linux_board_on_arm.py)
#   make lx106    the portable core and application compiled for the ESP8266 (xtensa-lx106-elf-g++, -Werror)
PI_APT_PKGS    := crossbuild-essential-arm64 crossbuild-essential-armhf qemu-user
LX106_APT_PKGS := gcc-xtensa-lx106 picolibc-xtensa-lx106-elf
PI_TRIPLETS    := x86_64 aarch64-linux-gnu arm-linux-gnueabihf
.PHONY: pi-packages lx106-packages pi test-pi lx106 bench-lx106
pi-packages:
	@$(MAKE) --no-print-directory system-packages APT_PKGS="$(PI_APT_PKGS)"
lx106-packages:
	@$(MAKE) --no-print-directory system-packages APT_PKGS="$(LX106_APT_PKGS)"
pi: system-packages pi-packages $(PY_SETUP)
	@for t in $(PI_TRIPLETS); do \
	  cmake -S . -B build/pi/$$t $$([ $$t = x86_64 ] || echo -DCMAKE_TOOLCHAIN_FILE=cmake/toolchains/$$t.cmake) \
	    -DSTRAPDOWN_BUILD_TESTS=ON -DCMAKE_BUILD_TYPE=Release -DPython_EXECUTABLE=$(abspath $(PY)) >/dev/null && \
	  cmake --build build/pi/$$t -j2 --target strapdown-linux-board fake_i2c_dev || exit 1; done
test-pi: pi
	$(PY) -m pytest tests/platform/linux
lx106: lx106-packages $(PY_SETUP)
	$(MAKE) --no-print-directory -f firmware/platform/esp8266/Makefile PYTHON=$(abspath $(PY)) NATIVE=$(NATIVE)
bench-lx106: lx106-packages $(PY_SETUP)
	@$(MAKE) --no-print-directory -s -f firmware/platform/esp8266/Makefile PYTHON=$(abspath $(PY)) NATIVE=$(NATIVE) sizes
