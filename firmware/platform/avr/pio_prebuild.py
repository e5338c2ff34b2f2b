"""PlatformIO pre-build script of the AVR environments (platformio.ini): what the Makefile build
(firmware/platform/avr/Makefile) gets from the native tree, generated here into the build
directory: Eigen's include path and the MAVLink C headers (firmware/protocol/pio_mavlink.py), and
the AVR's receive table (receive_crcs.py)."""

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
