"""The compiler flags of the estimator core's objects in the PlatformIO AVR build, as
firmware/platform/avr/Makefile gives them: the environment's flags without those only the
application gets (link-time optimisation, and on the ATmega328P its APP_OPT), plus the core's own
(the Makefile's CORE_OPT). platformio.ini names both lists per environment (custom_app_only_flags,
custom_core_flags; tests/avr/test_avr_build_agreement.py holds them to the Makefile), and
pio_prebuild.py applies them to each object under firmware/core/ through a build middleware."""

import os


def is_core_source(path, root):
    """Whether `path` (a source file) is one of the estimator core's, firmware/core/*."""
    core = os.path.join(os.path.abspath(root), "firmware", "core") + os.sep
    return os.path.abspath(path).startswith(core)


def core_flags(flags, app_only, core):
    """`flags` (an environment's CCFLAGS) for a core object: without `app_only`, with `core` after."""
    return [flag for flag in flags if flag not in app_only] + list(core)
