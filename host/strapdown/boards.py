"""What can be flashed and where: the PlatformIO environments of platformio.ini, and the serial
ports that look like boards (by the USB vendor and product ids of the usual ESP32 and Arduino
USB-serial chips)."""

from __future__ import annotations

import configparser
import re
from dataclasses import dataclass
from pathlib import Path
from typing import Dict, List, Optional

from .errors import StrapdownError

# USB ids of the chips boards put between their UART and USB (as the port lists them).
KNOWN_USB_CHIPS: Dict[tuple, str] = {
    (0x10C4, 0xEA60): "Silicon Labs CP210x (most ESP32 DevKits)",
    (0x1A86, 0x7523): "WCH CH340 (ESP32 and Nano clones)",
    (0x1A86, 0x55D4): "WCH CH9102 (ESP32 DevKits)",
    (0x303A, 0x1001): "Espressif USB-JTAG/serial (ESP32-S3, ESP32-C3)",
    (0x303A, 0x0002): "Espressif USB CDC (ESP32-S2, ESP32-S3)",
    (0x0403, 0x6001): "FTDI FT232R",
    (0x0403, 0x6015): "FTDI FT231X",
    (0x2341, 0x0043): "Arduino Uno",
    (0x2341, 0x0001): "Arduino Uno",
    (0x2A03, 0x0043): "Arduino Uno",
    (0x2341, 0x0042): "Arduino Mega 2560",
    (0x2341, 0x0010): "Arduino Mega 2560",
    (0x2A03, 0x0042): "Arduino Mega 2560",
}


@dataclass
class Environment:
    name: str
    board: str
    platform: str
    description: str
    monitor_speed: Optional[int]
    # What to do once it runs (platformio.ini's custom_after_flash: wiring, the commands, what the
    # board leaves out), one instruction a line; `strapdown flash` prints it after the check.
    after_flash: str = ""


@dataclass
class BoardPort:
    device: str
    chip: str
    description: str


def repository_root() -> Optional[Path]:
    """The checkout this package runs from (an editable install), or the current directory's."""
    for start in (Path.cwd(), Path(__file__).resolve().parent):
        for directory in (start, *start.parents):
            if (directory / "platformio.ini").is_file() and (directory / "firmware").is_dir():
                return directory
    return None


def platformio_ini() -> Path:
    root = repository_root()
    if root is None:
        raise StrapdownError("platformio.ini not found", "run this in the Strapdown repository (it builds the firmware)")
    return root / "platformio.ini"


def included_items(root: Path, relative: str) -> str:
    """The items of a firmware-side list (one a line, `#` comments): a fact the firmware's build
    owns, written once there and read here (e.g. what the Uno build leaves out:
    firmware/app/extras/minimal/left_out.txt), joined with "; "."""
    try:
        lines = (root / relative).read_text(encoding="utf-8").splitlines()
    except OSError as exc:
        raise StrapdownError(f"platformio.ini includes {relative}, which cannot be read: {exc.strerror}") from None
    return "; ".join(line.strip() for line in lines if line.strip() and not line.lstrip().startswith("#"))


def expand_includes(text: str, root: Path) -> str:
    """custom_after_flash with each {include:FILE} (relative to platformio.ini) replaced by its items."""
    return re.sub(r"\{include:([^{}]+)\}", lambda m: included_items(root, m.group(1).strip()), text)


def environments(path: Optional[Path] = None) -> List[Environment]:
    path = path or platformio_ini()
    parser = configparser.ConfigParser(interpolation=None, inline_comment_prefixes=(";",))
    try:
        parser.read(path)
    except configparser.Error as exc:
        raise StrapdownError(f"{path} is not a valid platformio.ini: {exc}") from None

    def option(section: str, key: str, seen=()) -> Optional[str]:
        if parser.has_option(section, key):
            return parser.get(section, key).strip()
        parent = parser.get(section, "extends", fallback="").strip()
        if parent and parent not in seen and parser.has_section(parent):
            return option(parent, key, seen + (section,))
        return None

    found = []
    for section in parser.sections():
        if not section.startswith("env:"):
            continue
        speed = option(section, "monitor_speed")
        found.append(Environment(section[4:], option(section, "board") or "?", option(section, "platform") or "?",
                                 option(section, "custom_description") or "", int(speed) if speed else None,
                                 expand_includes(option(section, "custom_after_flash") or "", Path(path).parent)))
    return found


def environment(name: str) -> Environment:
    envs = environments()
    for env in envs:
        if env.name == name:
            return env
    raise StrapdownError(f"no board environment {name!r}",
                         f"`strapdown boards` lists them: {', '.join(e.name for e in envs)}")


def board_ports() -> List[BoardPort]:
    """Serial ports whose USB ids are those of a board's USB-serial chip."""
    try:
        from serial.tools import list_ports
    except ImportError:
        return []
    found = []
    for port in sorted(list_ports.comports(), key=lambda p: p.device):
        chip = KNOWN_USB_CHIPS.get((port.vid, port.pid)) if port.vid is not None else None
        if chip:
            found.append(BoardPort(port.device, chip, port.description or ""))
    return found
