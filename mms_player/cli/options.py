"""Options the subcommands share: which dictionary (all that read one); how the MMS is timed and read
(check, realize, render)."""

from __future__ import annotations

import argparse
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from converter.timeline.result import PlanOptions

def add_dictionary_option(p: argparse.ArgumentParser) -> None:
    """--dictionary DIR, repeatable: the folders are stacked, the first that has a gloss wins."""
    p.add_argument("--dictionary", metavar="DIR", action="append", default=None,
                   help="sign dictionary folder (index.json or <class>/<GLOSS>.bvh); repeat to stack them, "
                        "first match wins; @builtin stands for the built-in stack (recorded finger "
                        "alphabet over the demo), the default")


def add_plan_options(p: argparse.ArgumentParser) -> None:
    """--dictionary, --relative/--absolute (dest `mode`), --ignore-gloss-duration, --without-inflection.
    The caller sets the default of `mode`."""
    add_dictionary_option(p)
    mode = p.add_mutually_exclusive_group()
    mode.add_argument("--relative", dest="mode", action="store_const", const="relative",
                      help="timing from duration/transition (default: inferred)")
    mode.add_argument("--absolute", dest="mode", action="store_const", const="absolute",
                      help="timing from framestart/frameend, in seconds (default: inferred)")
    p.add_argument("--ignore-gloss-duration", action="store_true",
                   help="play every sign at its recorded length (as 100%%)")
    p.add_argument("--without-inflection", action="store_true", help="skip every inflection column")


def add_mirror_option(p: argparse.ArgumentParser) -> None:
    p.add_argument("--mirror", action="store_true", help="left-handed signer: mirror the sides")


def plan_options(args: argparse.Namespace, unknown: str = "error") -> PlanOptions:
    """The PlanOptions the shared flags ask for."""
    from converter.timeline.result import PlanOptions

    return PlanOptions(mode=args.mode, ignore_gloss_duration=args.ignore_gloss_duration,
                       without_inflection=args.without_inflection, unknown=unknown)
