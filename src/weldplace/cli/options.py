"""The options of a placement case, made from the one table of fields (`case.schema`).

`field_option` makes the click option of one field (type, range, unit, default and help
from its `Field`); `case_command` gives a command every case option, ``--case``,
``--json`` and ``--out``, and hands it the checked `ProblemSpec` (and the built `Problem`).

``--case FILE`` (black's pattern): the case file's values become the defaults of these
options, so options given on the command line override the file; what a command has no
option for (obstacles, the joint-step rule, the objective outside ``optimize``) comes from
the file as it is, and the file's bounds are amended by ``--bound`` and ``--fix``.
"""

from __future__ import annotations

import functools
import inspect
from dataclasses import replace
from pathlib import Path

import click
import numpy as np
from click.core import ParameterSource

from weldplace.case.schema import OPTION_FIELDS, described
from weldplace.cell.placement import VARIABLES, Bounds
from weldplace.cli.common import FINITE, json_option, make_force, out_option
from weldplace.errors import CaseFileError, InputError
from weldplace.objective.spec import PER_SEAM_ATTRS, PROCESS_FIELDS, SEAM_ATTRS, Field, ProblemSpec

#: where `case_option` leaves the case file it read
CASE_META = "weldplace.case"
CASE_PATH_META = "weldplace.case.path"
#: the seam file's fields (left out of a command that places its own point, like ``map``)
SEAM_FILE = ("seam", "seam_unit", "seam_edge", "seam_face", "seam_reverse", "spacing_mm")
#: fields whose option only a command that asks for it has (the case file's value holds
#: elsewhere): what the search optimises, the resonance constraint and the process moves
ON_REQUEST = ("objective", "combine", "min_frequency_margin_pct", "spindle_rpm", *PROCESS_FIELDS)
#: the option that may be given more than once: each a seam of one part (docs/multiseam.md)
MULTIPLE = ("seam",)
#: the commands that take a case of several seams (the others refuse it in one line)
PART_COMMANDS = ("optimize", "evaluate", "positioner", "compensate", "modes")
_SAME = object()


class FieldType(click.ParamType):
    """Converts an option's text to its field's kind and checks it with `Field.problem`,
    the check a case-file value passes. A value from the case file (click's default map)
    that this command narrows away is blamed on the file and key, not on the option."""

    def __init__(self, field: Field, choices: tuple[str, ...] | None = None):
        self.field = field
        self.choices = choices or field.choices
        self.name = "choice" if self.choices else field.kind

    def get_metavar(self, param, ctx=None) -> str | None:
        return f"[{'|'.join(self.choices)}]" if self.choices else None

    def convert(self, value, param, ctx):
        f = self.field
        if value is None:
            return value
        if f.kind in ("float", "int") and not isinstance(value, int | float):
            try:
                value = float(value) if f.kind == "float" else int(value)
            except (TypeError, ValueError):
                self.fail(f"{value!r} is not a valid {f.kind}", param, ctx)
        value = f.canonical(value)
        what = f.problem(value)
        if what is None and self.choices is not f.choices and value not in self.choices:
            what = f"{value!r} is not one of {', '.join(self.choices)} (for this command)"
        if what is None:
            return value
        path = None if ctx is None else ctx.meta.get(CASE_PATH_META)
        if path is not None and ctx.get_parameter_source(param.name) is ParameterSource.DEFAULT_MAP:
            raise CaseFileError(f"{path}: {f.where}: {what}")
        self.fail(what, param, ctx)


def _help(f: Field, note: str) -> str:
    text = described(f)
    return text[0].upper() + text[1:] + "." + (f" {note}" if note else "")


def field_option(attr: str, *, default=_SAME, note: str = "", choices=None):
    """The click option of the field ``attr`` (`case.schema.OPTION_FIELDS`), declared by
    its `Field`. A command may give another ``default`` or narrow the ``choices``; it says
    why in ``note`` (appended to the help)."""
    f = OPTION_FIELDS[attr]
    if f.kind == "bool":
        return click.option(f.option, f.param_name, is_flag=True, help=_help(f, note))
    default = f.default if default is _SAME else default
    if attr in MULTIPLE:  # given twice or more: the seams of one part (none: the case's)
        return click.option(
            f.option,
            f.param_name,
            type=FieldType(f, choices),
            multiple=True,
            show_default=str(default),
            metavar=f.metavar or None,
            help=_help(
                f,
                note + " Give it twice or more for a part of several seams, "
                "welded in that order (docs/multiseam.md).",
            ),
        )
    return click.option(
        f.option,
        f.param_name,
        type=FieldType(f, choices),
        default=default,
        show_default=default is not None,
        metavar=f.metavar or None,
        help=_help(f, note),
    )


def _case_defaults(case) -> dict:
    """Click parameter name → value from a case file (`case.file.Case`)."""
    out = {}
    for attr, f in OPTION_FIELDS.items():
        owner = case if f.section == "optimizer" else case.problem
        if attr in MULTIPLE:  # not given: the case's own seam(s) (`spec_from_values`)
            continue
        value = getattr(owner, attr)
        if value is not None:
            out[f.param_name] = (not value) if f.negated else value
    return out


def _read_case_option(ctx: click.Context, _param, value):
    if value is None:
        return None
    from weldplace.case.file import read_case

    case = read_case(value)
    names = {p.name for p in ctx.command.params}
    defaults = {k: v for k, v in _case_defaults(case).items() if k in names}
    ctx.default_map = {**(ctx.default_map or {}), **defaults}
    ctx.meta[CASE_META], ctx.meta[CASE_PATH_META] = case, value
    return value


case_option = click.option(
    "--case",
    "case_file",
    type=click.Path(dir_okay=False, path_type=Path),
    is_eager=True,
    expose_value=False,
    callback=_read_case_option,
    metavar="FILE.toml",
    help="Case file (weldplace case init writes one); options given here override it.",
)


def case_from_context():
    """The `case.file.Case` read by ``--case``, or None."""
    ctx = click.get_current_context(silent=True)
    return None if ctx is None else ctx.meta.get(CASE_META)


bound_option = click.option(
    "--bound",
    "bound",
    type=(click.Choice(VARIABLES), FINITE, FINITE),
    multiple=True,
    metavar="VAR LO HI",
    help="Search VAR in [LO, HI] (m or °). Repeatable.",
)
fix_option = click.option(
    "--fix",
    "fix",
    type=(click.Choice(VARIABLES), FINITE),
    multiple=True,
    metavar="VAR VALUE",
    help="Hold VAR (x y z A B C) at VALUE (m or °). Repeatable. The paper fixes y = 0.",
)


def _fields(seam: bool, extra: tuple[str, ...]) -> list[Field]:
    """The problem fields whose options a case command has, in table order."""
    return [
        f
        for a, f in OPTION_FIELDS.items()
        if f.section != "optimizer"
        and (seam or a not in SEAM_FILE)
        and (a not in ON_REQUEST or a in extra)
    ]


def case_command(
    *,
    bounds: bool = True,
    seam: bool = True,
    search: bool = True,
    extra: tuple[str, ...] = (),
    out: str | None = None,
    out_default: Path | None = None,
    out_required: bool = False,
):
    """Decorator of a case command: the options of every problem field (`_fields`; the
    ``extra`` ones of `ON_REQUEST` too), ``--bound``/``--fix`` (``bounds``), ``--case``,
    ``--out DIR`` (when ``out`` gives its help) and ``--json``.

    The command receives ``spec`` (the checked `ProblemSpec`: the case file's, amended by
    the options) in place of the options, ``problem`` (``spec.build()``) when it has that
    parameter, and an option's own value when it has a parameter of that name. With
    ``search`` at least one placement variable must be left free; ``out_required`` refuses
    a missing ``--out`` before any work.
    """
    flds = _fields(seam, extra)

    def deco(f):
        wants = inspect.signature(f).parameters

        @functools.wraps(f)
        def command(*args, **kw):
            if out_required and kw.get("out_dir") is None:
                raise click.BadParameter("is required", param_hint="--out")
            values = {fl.attr: kw.pop(fl.param_name) for fl in flds}
            for fl in flds:
                if fl.param_name in wants:
                    kw[fl.param_name] = values[fl.attr]
            ctx = click.get_current_context()
            given = {
                fl.attr
                for fl in flds
                if ctx.get_parameter_source(fl.param_name) is ParameterSource.COMMANDLINE
            }
            spec = spec_from_values(
                values, kw.pop("bound", ()), kw.pop("fix", ()), search, case_from_context(), given
            )
            if spec.seams and ctx.info_name not in PART_COMMANDS:
                raise InputError(
                    f"{ctx.info_name} takes one seam; this case has {len(spec.seams)} "
                    "([[seam]] tables or --seam given more than once)",
                    f"of the case commands, {', '.join(PART_COMMANDS)} take a whole part "
                    "(docs/multiseam.md); give "
                    + ("one --seam here" if seam else "this command a case of one seam"),
                )
            if "spec" in wants:
                kw["spec"] = spec
            if "problem" in wants:
                kw["problem"] = spec.build()
            return f(*args, **kw)

        opts = [json_option]
        if out is not None:
            opts.append(out_option(out, out_default))
        if bounds:
            opts += [bound_option, fix_option]
        opts += [field_option(fl.attr) for fl in reversed(flds)]
        opts.append(case_option)
        for o in opts:
            command = o(command)
        return command

    return deco


def spec_from_values(
    values: dict, bound=(), fix=(), search=True, case=None, given=None
) -> ProblemSpec:
    """The `ProblemSpec` of ``case`` (a `case.file.Case`; None: the default case) with the
    option ``values`` (attribute → value, flags as given: ``cell`` holds ``--no-cell``)
    and the ``--bound``/``--fix`` amendments, checked where one field's range cannot say
    it (the force, the bounds, a free variable when ``search``).

    ``seam`` is a tuple (`MULTIPLE`): empty keeps the case's seam(s), one replaces them,
    two or more make a part of those seams, each with the seam options' values. On a
    case of several seams, an option in ``given`` (attributes set on the command line)
    overrides every seam's own value."""
    base = ProblemSpec() if case is None else case.problem
    given = set() if given is None else set(given)
    changes = {}
    for attr, value in values.items():
        changes[attr] = (not value) if OPTION_FIELDS[attr].negated else value
    seams = changes.pop("seam", ())
    if isinstance(seams, str):
        seams = (seams,)
    spec = replace(base, **changes)
    if len(seams) == 1:
        spec = replace(spec, seam=seams[0], seams=())
    elif len(seams) > 1:
        own = {a: getattr(spec, a) for a in SEAM_ATTRS if a != "seam"}
        spec = replace(spec, seams=tuple({**own, "seam": name} for name in seams))
    elif spec.seams:  # the case's seams, with the options given here over their own
        over = {a: changes[a] for a in given if a in changes and a in PER_SEAM_ATTRS}
        spec = replace(spec, seams=tuple({**s, **over} for s in spec.seams))
    if {"F_d", "F_r", "F_l"} & set(values):
        make_force(spec.F_d, spec.F_r, spec.F_l)
    bounds = Bounds(spec.lower, spec.upper)
    for var, lo, hi in bound:
        bounds = bounds.with_range(var, lo, hi)
    for var, value in fix:
        bounds = bounds.with_fixed(var, value)
    Bounds(bounds.lower, bounds.upper)  # validates
    if search and bool(np.all(bounds.fixed)):
        raise click.BadParameter(
            "every placement variable is fixed: nothing to search "
            "(use weldplace evaluate --placement for one placement)",
            param_hint="--fix" if fix or case is None else "--fix/[bounds] of the case file",
        )
    return replace(spec, lower=bounds.lower, upper=bounds.upper).absolute()
