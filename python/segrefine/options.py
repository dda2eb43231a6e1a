"""refine() options given as text (manifest cells, command-line flags), typed by the core's own defaults: the names
and types come from `_segrefine.refine_defaults()`, so there is no second list of options to keep in step."""
import argparse

import _segrefine

DEFAULTS = _segrefine.refine_defaults()
_TRUE, _FALSE = {"true", "yes", "1"}, {"false", "no", "0"}


def option_type(name):
    """The Python type of an option's values. A None default means "automatic" for a number (fidelity)."""
    default = DEFAULTS[name]
    return float if default is None else type(default)


def parse_option(name, text):
    """`text` as a value of option `name`; ValueError saying what was expected. The core checks ranges and enum
    spellings itself when it refines."""
    if name not in DEFAULTS:
        raise ValueError(f"refine() has no option '{name}' (its options: {', '.join(DEFAULTS)})")
    kind = option_type(name)
    if kind is bool:
        if text.strip().lower() in _TRUE | _FALSE:
            return text.strip().lower() in _TRUE
        raise ValueError(f"{name} must be true or false, got '{text}'")
    try:
        return kind(text.strip()) if kind is not str else text.strip()
    except ValueError:
        expected = {int: "an integer", float: "a number"}[kind]
        raise ValueError(f"{name} must be {expected}, got '{text}'") from None


def add_option_flags(parser):
    """One flag per refine option (`--max-steps N`, `--keep-segments/--no-keep-segments`, ...); only the flags given
    end up in the parsed namespace."""
    group = parser.add_argument_group("refine options (defaults: the core's refine_defaults())")
    for name, default in DEFAULTS.items():
        flag = "--" + name.replace("_", "-")
        if option_type(name) is bool:
            group.add_argument(flag, dest=name, action=argparse.BooleanOptionalAction, default=argparse.SUPPRESS,
                               help=f"default {default}")
        else:
            group.add_argument(flag, dest=name, metavar="VALUE", default=argparse.SUPPRESS,
                               type=lambda text, name=name: _flag_value(name, text), help=f"default {default!r}")


def _flag_value(name, text):
    try:
        return parse_option(name, text)
    except ValueError as e:
        raise argparse.ArgumentTypeError(str(e)) from None


def given_options(namespace):
    """The refine options set on the command line, {name: value}."""
    return {name: value for name, value in vars(namespace).items() if name in DEFAULTS}
