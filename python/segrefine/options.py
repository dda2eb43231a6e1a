"""refine() options given as text (manifest cells, command-line flags), read with the core's options schema
(`_segrefine.options_schema()`: names, types, defaults, spellings), so there is no second list of options to keep in
step. The core checks the ranges when it refines."""
import argparse

import _segrefine

SCHEMA = {option["name"]: option for option in _segrefine.options_schema()}
_TRUE, _FALSE = {"true", "yes", "1"}, {"false", "no", "0"}
_TYPES = {"int": (int, "an integer"), "float": (float, "a number")}


def parse_option(name, text):
    """`text` as a value of option `name`; ValueError saying what was expected."""
    if name not in SCHEMA:
        raise ValueError(f"refine() has no option '{name}' (its options: {', '.join(SCHEMA)})")
    option, text = SCHEMA[name], text.strip()
    if option["type"] == "bool":
        if text.lower() in _TRUE | _FALSE:
            return text.lower() in _TRUE
        raise ValueError(f"{name} must be true or false, got '{text}'")
    if option["type"] == "str":
        if option["spellings"] is not None and text not in option["spellings"]:
            raise ValueError(f"{name} must be one of {', '.join(option['allowed'])}, got '{text}'")
        return text
    kind, expected = _TYPES[option["type"]]
    try:
        return kind(text)
    except ValueError:
        raise ValueError(f"{name} must be {expected}, got '{text}'") from None


def add_option_flags(parser):
    """One flag per refine option (`--max-steps N`, `--keep-segments/--no-keep-segments`, ...); only the flags given
    end up in the parsed namespace."""
    group = parser.add_argument_group("refine options (defaults: the core's)")
    for name, option in SCHEMA.items():
        flag, text = "--" + name.replace("_", "-"), f"{option['help']} (default {option['default']!r})"
        if option["type"] == "bool":
            group.add_argument(flag, dest=name, action=argparse.BooleanOptionalAction, default=argparse.SUPPRESS,
                               help=text)
        else:
            group.add_argument(flag, dest=name, metavar="VALUE", default=argparse.SUPPRESS, help=text,
                               type=lambda value, name=name: _flag_value(name, value))


def _flag_value(name, text):
    try:
        return parse_option(name, text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def given_options(namespace):
    """The refine options set on the command line, {name: value}."""
    return {name: value for name, value in vars(namespace).items() if name in SCHEMA}
