"""Device settings commands: `params list|get|set|save` and `signing setup|disable`."""

from __future__ import annotations

import argparse

from ..errors import StrapdownError
from ..validation import POSITIVE_SECONDS
from .link_options import add_link_arguments, open_client


def _params_list(client, system, args) -> None:
    for name, (value, _type, _index) in sorted(client.parameters(system).items()):
        print(f"{name:<16} {value:.7g}")  # float32: seven significant digits


def _params_get(client, system, args) -> None:
    if not args.name:
        raise StrapdownError("params get needs a NAME", "e.g. strapdown params get MEKF_ACC_TAU --udp 14550")
    print(f"{args.name} {client.get(system, args.name).param_value:.7g}")


def _check_set(args) -> float:
    """The value of `params set NAME VALUE`, checked against the firmware's own table (name, type,
    range) before any link is opened."""
    from ..parameter_schema import validate

    if not args.name or args.value is None:
        raise StrapdownError("params set needs NAME VALUE", "e.g. strapdown params set MEKF_ACC_TAU 2 --udp 14550")
    return validate(args.name, args.value)


def _params_set(client, system, args) -> None:
    echo = client.set(system, args.name, _check_set(args))
    print(f"{args.name} {echo.param_value:.7g} (on the device; `strapdown params save` keeps it)")


def _params_save(client, system, args) -> None:
    client.save(system)
    print("saved on the device")


PARAMS_ACTIONS = {"list": _params_list, "get": _params_get, "set": _params_set, "save": _params_save}


def cmd_params(args: argparse.Namespace) -> int:
    if args.action == "set":
        _check_set(args)
    client = open_client(args)
    try:
        PARAMS_ACTIONS[args.action](client, client.wait_for_device(args.timeout), args)
    finally:
        client.close()
    return 0


def cmd_signing(args: argparse.Namespace) -> int:
    import time

    from ..protocol import dialect
    from ..signing import generate_key, key_file_path, load_key, signing_timestamp

    if not args.serial:
        raise StrapdownError("the signing key is set over USB serial only", "use --serial PORT")
    if args.action == "setup":
        path = key_file_path(args.key_file)
        if path is None:
            raise StrapdownError("say where the key is", "--key-file PATH (add --generate to create it)")
        key = generate_key(path) if args.generate else load_key(path)
    else:
        key = bytes(32)  # all zeros: signing off
    client = open_client(args, signed=False)  # the device is not signing yet: talk to it unsigned
    try:
        system = client.wait_for_device(args.timeout)
        client.setup_signing(system, key, signing_timestamp())
        answer = client.wait_for(lambda m: m.get_type() == "STATUSTEXT" and "sign" in m.text, 3.0)
        if answer is None:
            raise StrapdownError("the device did not confirm the signing setup", "is its firmware recent?")
        # A refusal comes as a warning (or worse): "signing key refused: only over USB serial",
        # "signing: not in this build (USB serial only)" on a board built without signing (the Uno);
        # a confirmation as INFO, which may still say that the key could not be saved.
        if answer.severity <= dialect().MAV_SEVERITY_WARNING or "NOT" in answer.text:
            raise StrapdownError(f"the device says: {answer.text}")
        print(f"device: {answer.text}")
        time.sleep(0.1)
    finally:
        client.close()
    return 0


def register(commands) -> None:
    params = commands.add_parser("params", help="list, read, set and save the device's parameters")
    params.add_argument("action", choices=list(PARAMS_ACTIONS))
    params.add_argument("name", nargs="?")
    params.add_argument("value", nargs="?")
    add_link_arguments(params)
    params.add_argument("--timeout", type=POSITIVE_SECONDS, default=5.0, metavar="S", help="how long to wait for the device")
    params.set_defaults(handler=cmd_params)

    signing = commands.add_parser("signing", help="MAVLink 2 signing: set the key on the device (USB serial only)")
    signing.add_argument("action", choices=["setup", "disable"])
    add_link_arguments(signing, kinds=("serial",), signing=False)
    signing.add_argument("--key-file", metavar="PATH", help="64 hex digits; also $STRAPDOWN_KEY_FILE")
    signing.add_argument("--generate", action="store_true", help="create a new random key file (mode 0600)")
    signing.add_argument("--timeout", type=POSITIVE_SECONDS, default=5.0, metavar="S")
    signing.set_defaults(handler=cmd_signing)
