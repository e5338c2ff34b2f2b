"""The AVR firmware has two builds: firmware/platform/avr/Makefile (`make avr`, what the simulator
tests run) and platformio.ini's [avr] environments (`strapdown flash --board megaatmega2560`, with
PlatformIO's own avr-gcc). PlatformIO's registry is unreachable here, so the second is never built:
this test holds it to the first — the same sources and the same compiler flags, apart from those
PlatformIO's atmelavr platform or the pre-build script (firmware/platform/avr/pio_prebuild.py)
supply themselves."""

import configparser
import glob
import os
import shlex
import subprocess
import sys

import pytest

from avr_sim import REPO

sys.path.insert(0, str(REPO / "firmware" / "platform" / "avr"))
from pio_core_flags import core_flags, is_core_source  # noqa: E402

# Supplied by PlatformIO's atmelavr platform for the board (its builder's CCFLAGS and the board's
# f_cpu and mcu), not by build_flags.
PLATFORM_FLAGS = {"-Os", "-Wall", "-ffunction-sections", "-fdata-sections"}
PLATFORM_PREFIXES = ("-mmcu=", "-DF_CPU=")
# Warnings only: the Makefile turns our files' warnings into errors (its compile rule); PlatformIO
# builds for a user, who should not be stopped by a warning.
WARNING_ONLY = {"-Wextra"}


# Each AVR environment and the chip it builds for (the board's MCU, PlatformIO's board manifest).
ENVIRONMENTS = {"megaatmega2560": "atmega2560", "uno": "atmega328p", "nanoatmega328": "atmega328p"}


def makefile(variable, mcu="atmega2560", **variables):
    result = subprocess.run(["make", "-s", "--no-print-directory", "-f", "firmware/platform/avr/Makefile",
                             f"print-{variable}", f"PYTHON={sys.executable}", f"MCU={mcu}",
                             *(f"{k}={v}" for k, v in variables.items())],
                            cwd=REPO, capture_output=True, text=True, check=True)
    return shlex.split(result.stdout)


def platformio():
    ini = configparser.ConfigParser(interpolation=None, inline_comment_prefixes=(";",))
    ini.read(REPO / "platformio.ini", encoding="utf-8")
    return ini


def platformio_avr():
    return platformio()["avr"]


def option(ini, section, key):
    """An option as PlatformIO resolves it: through `extends`, with ${section.key} expanded."""
    while not ini.has_option(section, key):
        section = ini.get(section, "extends")
    tokens = []
    for token in ini.get(section, key).split():
        if token.startswith("${") and token.endswith("}"):
            other, name = token[2:-1].split(".")
            tokens += option(ini, other, name)
        else:
            tokens.append(token)
    return tokens


def test_the_same_sources():
    filters = platformio_avr()["build_src_filter"].split()
    assert filters[0] == "-<*>"
    assert all(f.startswith("+<") and f.endswith(">") for f in filters[1:]), filters
    selected = set()
    for pattern in filters[1:]:
        selected |= {os.path.relpath(p, REPO) for p in glob.glob(str(REPO / "firmware" / pattern[2:-1]))}
    assert sorted(selected) == sorted(makefile("BOARD_SRC"))
    assert "firmware/app/device_application.cpp" in selected
    ini = platformio()
    for env in ENVIRONMENTS:  # no environment filters its own
        assert option(ini, f"env:{env}", "build_src_filter") == filters


def ours(mcu, **variables):
    generated = set(makefile("MAVLINK", mcu) + makefile("EIGEN", mcu) + makefile("RECEIVE_CRCS", mcu))
    tokens = makefile("CPPFLAGS", mcu, **variables) + makefile("CXXFLAGS", mcu, **variables) + makefile("OPT", mcu)
    tokens += makefile("SOFT_FLOAT_LINK", mcu)  # the link's --wrap of the soft-float routines (PlatformIO: LINKFLAGS)
    kept = []
    for i, flag in enumerate(tokens):
        if flag == "-include" or (i > 0 and tokens[i - 1] == "-include"):
            continue  # the receive table: the pre-build script's -include
        if flag.startswith("-I") and flag[2:] in generated:
            continue  # Eigen and the MAVLink headers: the pre-build script's CPPPATH
        if flag in PLATFORM_FLAGS or flag.startswith(PLATFORM_PREFIXES) or flag in WARNING_ONLY:
            continue
        kept.append(flag)
    return kept


@pytest.mark.parametrize("env", ENVIRONMENTS)
def test_the_same_flags(env):
    """Every AVR environment's flags are the Makefile's for its chip: the common ones and the
    chip's own (estimators, serial rings, default rate)."""
    mcu = ENVIRONMENTS[env]
    theirs = option(platformio(), f"env:{env}", "build_flags")
    variables = {}
    if mcu == "atmega328p" and not (REPO / "firmware/app/estimators/mekf/estimator_bank.hpp").exists():
        # Until the Uno's estimator variant lands the Makefile falls back to AQUA-KF (and the 328P
        # build is over budget anyway); the environment already names the variant.
        variables["ESTIMATORS"] = "mekf"
    assert sorted(ours(mcu, **variables)) == sorted(theirs)
    # The estimator core's objects (the Makefile's `firmware/core/%.o: OPT := $(CORE_OPT)`): without
    # the application's OPT, with CORE_OPT; pio_prebuild.py applies both lists per object.
    ini = platformio()
    app_only, core = option(ini, f"env:{env}", "custom_app_only_flags"), option(ini, f"env:{env}", "custom_core_flags")
    assert sorted(app_only) == sorted(makefile("OPT", mcu)) and set(app_only) <= set(theirs)
    assert core == makefile("CORE_OPT", mcu)
    assert core_flags(theirs, app_only, core) == [flag for flag in theirs if flag not in makefile("OPT", mcu)] + core
    assert "-DSTRAPDOWN_UART_RX_SIZE=64" in theirs
    assert f"-Ifirmware/app/estimators/{makefile('ESTIMATORS', mcu, **variables)[0]}" in theirs
    # What the application answers beyond the common set (firmware/app/extras/<choice>): the
    # ATmega328P's minimal one, whose left_out.txt `strapdown flash` prints; the Mega all of it.
    extras = makefile("EXTRAS", mcu)
    assert extras == (["minimal"] if mcu == "atmega328p" else ["full"])
    assert f"-Ifirmware/app/extras/{extras[0]}" in theirs
    assert sum(flag.startswith("-Ifirmware/app/extras/") for flag in theirs) == 1


def test_the_core_flags_go_to_the_core_objects_only():
    """pio_prebuild.py's middleware: which sources are the core's, and its flags for them."""
    assert is_core_source(REPO / "firmware/core/multiplicative_kalman_filter.cpp", REPO)
    assert not is_core_source(REPO / "firmware/app/device_application.cpp", REPO)
    assert not is_core_source(REPO / "firmware/platform/avr/avr_clock.cpp", REPO)
    assert core_flags(["-Os", "-flto", "-mstrict-X", "-mrelax"], ["-flto", "-mstrict-X"], ["-mstrict-X", "-fno-tree-pre"]) == [
        "-Os", "-mrelax", "-mstrict-X", "-fno-tree-pre"]
    script = (REPO / "firmware/platform/avr/pio_prebuild.py").read_text()
    assert "env.AddBuildMiddleware(core_object)" in script and '"custom_core_flags"' in script


def test_the_chips_budgets_are_those_of_their_bootloaders():
    """The Makefile's flash budget per chip: what the board's bootloader leaves (Arduino's
    boards.txt upload.maximum_size): Optiboot's 512 B on the Uno/Nano, 8 KB on the Mega."""
    assert makefile("FLASH_BUDGET", "atmega328p") == ["32256"] and makefile("RAM_SIZE", "atmega328p") == ["2048"]
    assert makefile("FLASH_BUDGET", "atmega2560") == ["253952"] and makefile("RAM_SIZE", "atmega2560") == ["8192"]
    ini = platformio()
    for env in ("uno", "nanoatmega328"):
        assert option(ini, f"env:{env}", "upload_protocol") == ["arduino"]  # Optiboot speaks STK500v1
        assert option(ini, f"env:{env}", "upload_speed") == ["115200"]


def test_a_board_firmware_over_its_budget_is_refused_in_one_line_and_board_if_fits_skips_it():
    """The Makefile's budget check on the ATmega328P's board firmware (its RAM budget forced over
    with an impossible stack reserve, whether or not the program fits today): the link fails with
    one `avr:` line saying by how much and leaves no ELF; `board-if-fits` (what `make avr` runs)
    prints it, says the chip is skipped and succeeds."""
    from avr_sim import BUILD, missing_tools

    if missing_tools():
        pytest.skip("AVR tools missing: " + ", ".join(missing_tools()) + " (make test-avr installs them)")
    elf = BUILD / "atmega328p" / "strapdown-board.elf"

    def make(target, **variables):
        return subprocess.run(["make", "-s", "--no-print-directory", "-f", "firmware/platform/avr/Makefile",
                               "MCU=atmega328p", f"PYTHON={sys.executable}", "-j2", target,
                               *(f"{k}={v}" for k, v in variables.items())],
                              cwd=REPO, capture_output=True, text=True, timeout=900)

    try:
        # The ELF is up to date with its objects: the changed budget alone links and checks it again.
        assert make("board-if-fits").returncode == 0
        refused = make("board", STACK_RESERVE=4000)
        assert refused.returncode != 0
        said = [line for line in refused.stdout.splitlines() if line.startswith("avr:")]
        assert len(said) == 1, refused.stdout + refused.stderr
        assert said[0].startswith("avr: atmega328p board firmware does not fit: ")
        assert "+ stack 4000 B + 64 B > 2048 B" in said[0]
        assert not elf.exists()
        skipped = make("board-if-fits", STACK_RESERVE=4000)
        assert skipped.returncode == 0, skipped.stdout + skipped.stderr
        assert said[0] in skipped.stdout and "avr: atmega328p skipped" in skipped.stdout
    finally:
        make("board-if-fits")  # the chip's real build back (its ELF when it fits)
