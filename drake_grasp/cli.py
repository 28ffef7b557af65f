"""The ``drake-grasp`` command line.

Every subcommand lives in a module of :mod:`drake_grasp.commands` that exposes
``register(subparsers)``; the module adds its parser and sets ``handler`` to a
function ``handler(args) -> int``. Heavy imports (pydrake, matplotlib) happen
inside the handlers so that ``drake-grasp --help`` stays fast.

Bad input never produces a traceback: a :class:`ValueError` (or ``OSError``
on an unwritable output, or ``MemoryError`` for a run too large) raised by a
handler is printed as one line on stderr and the process exits with status 2,
as does any argument-parsing error.

Values that start with a minus sign and a digit, a point, ``pi`` or ``inf``
(``--theta0 -0.5,1``, ``--vertices -1,0 1,0 0,1``, ``--theta -pi/8 0``) are
values, not options, for every option of every subcommand
(:data:`NUMBER_LIKE`); the list options of :mod:`drake_grasp.commands.common`
take their items separated by commas, spaces or both.
"""

from __future__ import annotations

import argparse
import importlib
import re
import sys

#: Modules that provide subcommands, in the order ``--help`` lists them.
SUBCOMMAND_MODULES = (
    "drake_grasp.commands.estimate",
    "drake_grasp.commands.objects",
    "drake_grasp.commands.reflex",
    "drake_grasp.commands.simulate",
    "drake_grasp.commands.experiment",
    "drake_grasp.commands.sweep",
    "drake_grasp.commands.figures",
    "drake_grasp.commands.convexity",
)

EXIT_USAGE = 2

#: A command-line word that is a (negative) number, a list of numbers or vertices, or a
#: multiple of pi, not an option: ``-0.5``, ``-0.5,1``, ``-1,0 1,0``, ``-.5``, ``-pi/8``, ``-inf``.
NUMBER_LIKE = re.compile(r"^-(\d|\.\d|pi|π|inf|nan)", re.IGNORECASE)


class OneLineArgumentParser(argparse.ArgumentParser):
    """An ``ArgumentParser`` whose errors are a single line on stderr and which reads a
    word that looks like a negative number (:data:`NUMBER_LIKE`) as a value.

    argparse takes ``-0.5`` for a value but ``-0.5,1`` or ``-pi/8`` for an unknown
    option; its negative-number pattern is widened here, once for every subcommand.
    """

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self._negative_number_matcher = NUMBER_LIKE

    def _get_values(self, action, arg_strings):
        # argparse drops a lone "--" value (``--angle=--``) and hands the action an empty list
        # in place of its value; an option that takes a value gets one.
        takes_value = action.nargs not in (argparse.OPTIONAL, argparse.ZERO_OR_MORE, argparse.REMAINDER,
                                           argparse.PARSER, 0)
        if action.option_strings and takes_value and arg_strings == ["--"]:
            self.error(f"argument {'/'.join(action.option_strings)}: expected a value, not '--'")
        return super()._get_values(action, arg_strings)

    def error(self, message):  # noqa: D401 - argparse API
        message = " ".join(str(message).split())
        self.exit(EXIT_USAGE, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineArgumentParser(
        prog="drake-grasp",
        description=(
            "On-line grasp estimator (Grupen & Coelho): force-closure and "
            "moment-closure behaviours composed by Luce's rule, run as Drake "
            "systems."
        ),
    )
    subparsers = parser.add_subparsers(
        dest="command", metavar="COMMAND", parser_class=OneLineArgumentParser
    )
    subparsers.required = True
    for module_name in SUBCOMMAND_MODULES:
        importlib.import_module(module_name).register(subparsers)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.handler(args) or 0)
    except (ValueError, OSError) as error:
        message = str(error).strip().splitlines()[0] if str(error).strip() else type(error).__name__
        print(f"drake-grasp {args.command}: error: {message}", file=sys.stderr)
        return EXIT_USAGE
    except MemoryError:
        print(f"drake-grasp {args.command}: error: out of memory: the run asked for more than this machine "
              "has (fewer --contacts, --trials or vertices)", file=sys.stderr)
        return EXIT_USAGE
    except KeyboardInterrupt:
        print(f"drake-grasp {args.command}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
