"""PlatformIO pre-build script of the AVR environments (platformio.ini): what the Makefile build
(firmware/platform/avr/Makefile) gets from the native tree, generated here into the build
directory: Eigen's include path and the MAVLink C headers (firmware/protocol/pio_mavlink.py), and
the AVR's receive table (receive_crcs.py); and the estimator core's own compiler flags, object by
object, as the Makefile has them (pio_core_flags.py)."""

import os
import subprocess
import sys

Import("env")  # noqa: F821  (SCons)

ROOT = env.subst("$PROJECT_DIR")  # noqa: F821
OUT = os.path.join(env.subst("$BUILD_DIR"), "strapdown_generated")  # noqa: F821
PYTHON = env.subst("$PYTHONEXE")  # noqa: F821


sys.path.insert(0, os.path.join(ROOT, "firmware", "protocol"))
from pio_mavlink import prepare  # noqa: E402

eigen, mavlink = prepare(PYTHON, ROOT, OUT)
crcs = os.path.join(OUT, "mavlink_receive_crcs.h")
subprocess.check_call([PYTHON, os.path.join(ROOT, "firmware", "platform", "avr", "receive_crcs.py"),
                       os.path.join(mavlink, "strapdown", "strapdown.h"), crcs])

# and avr-libc's CRC for MAVLink's (mavlink_crc.h), as the Makefile build has it
crc = os.path.join(ROOT, "firmware", "platform", "avr", "mavlink_crc.h")
env.Append(CPPPATH=[eigen, mavlink], CCFLAGS=["-include", crcs, "-include", crc])  # noqa: F821

# The estimator core's objects with the Makefile's flags for them (its OPT := $(CORE_OPT)): not the
# application's link-time optimisation (it made AQUA-KF's update 6 % slower) nor, on the ATmega328P,
# the application's APP_OPT, but the chip's CORE_OPT. A build middleware (PlatformIO >= 6.1) sees
# every source file of the build; the others keep the environment's flags.
sys.path.insert(0, os.path.join(ROOT, "firmware", "platform", "avr"))
from pio_core_flags import core_flags, is_core_source  # noqa: E402

APP_ONLY = env.GetProjectOption("custom_app_only_flags", "").split()  # noqa: F821
CORE = env.GetProjectOption("custom_core_flags", "").split()  # noqa: F821


def core_object(build_env, node):
    if not is_core_source(node.srcnode().get_abspath(), ROOT):
        return node
    return build_env.Object(node, CCFLAGS=core_flags(build_env["CCFLAGS"], APP_ONLY, CORE))


env.AddBuildMiddleware(core_object)  # noqa: F821
