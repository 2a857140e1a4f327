"""Generate the env page, ``docs/env.md``, from the ``SlipHopperEnv`` docstring.

As Gymnasium's docs scripts do for its environments, the page is the env class's docstring, section by
section (``## Description``, ``## Action Space``, ...), with the observation table taken from
:mod:`slip_model.observation` (the one home of the layout) and an at-a-glance table in front. The
docstring is the class's as the env module builds it (its Info and Termination lists are made from
:mod:`slip_env.hop_record` when the module is imported), so the page lists what ``info`` holds. Sphinx
runs this at every build (``docs/conf.py``, ``builder-inited``); by hand:

    python docs/scripts/gen_env_page.py            # writes docs/env.md
    python docs/scripts/gen_env_page.py --check    # exit 1 if docs/env.md differs from the docstring
"""

from __future__ import annotations

import argparse
import ast
import inspect
import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SOURCE = ROOT / "slip_env" / "hopper.py"
OBSERVATION_SOURCE = ROOT / "slip_model" / "observation.py"
OUT = ROOT / "docs" / "env.md"
CLASS_NAME = "SlipHopperEnv"

#: The sections every env page has (Gymnasium's, plus Info); the docstring must hold each one.
REQUIRED_SECTIONS = (
    "Description",
    "Action Space",
    "Observation Space",
    "Rewards",
    "Starting State",
    "Episode End",
    "Info",
    "Arguments",
    "Version History",
)

_ROLE = re.compile(r":(class|mod|meth|func|data|attr|exc):`([^`]+)`")


def class_docstring(path: Path, class_name: str) -> str:
    """The docstring of ``class_name`` in the module at ``path`` (under this checkout's root), as the
    imported module holds it, dedented (``inspect.cleandoc``)."""
    import importlib

    if str(ROOT) not in sys.path:
        sys.path.insert(0, str(ROOT))
    module = importlib.import_module(".".join(path.relative_to(ROOT).with_suffix("").parts))
    cls = getattr(module, class_name, None)
    if cls is None:
        raise SystemExit(f"{path}: no class {class_name}")
    if not cls.__doc__ or "<hop-measurements>" in cls.__doc__:
        raise SystemExit(f"{path}: class {class_name} has no complete docstring")
    return inspect.cleandoc(cls.__doc__)


def _terminations() -> tuple:
    from slip_env.hop_record import TERMINATIONS

    return TERMINATIONS


def module_docstring(path: Path) -> str:
    return inspect.cleandoc(ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or "")


def to_markdown(text: str) -> str:
    """reST inline markup of the docstrings as MyST Markdown: ``x`` -> `x`, :class:`a.B` -> {py:class}`a.B`."""
    text = _ROLE.sub(lambda m: f"{{py:{m.group(1)}}}`{m.group(2)}`", text)
    return text.replace("``", "`")


def split_sections(doc: str) -> list[tuple[str, str]]:
    """``[(heading, body), ...]`` for each ``## heading`` of the docstring, in order; ``### `` lines stay
    in their section's body."""
    sections: list[tuple[str, list[str]]] = []
    for line in doc.splitlines():
        if line.startswith("## "):
            sections.append((line[3:].strip(), []))
        elif sections:
            sections[-1][1].append(line)
        elif line.strip():
            raise SystemExit(f"{SOURCE}: text before the first '## ' section: {line!r}")
    return [(heading, "\n".join(body).strip()) for heading, body in sections]


def section_name(heading: str) -> str:
    """A heading's section name: ``"Info (per hop; ...)"`` -> ``"Info"``."""
    return heading.split(" (", 1)[0].strip()


def observation_table() -> str:
    """The observation layout table of :mod:`slip_model.observation`'s docstring, as it stands there."""
    lines = [line for line in module_docstring(OBSERVATION_SOURCE).splitlines() if line.startswith("|")]
    if not lines:
        raise SystemExit(f"{OBSERVATION_SOURCE}: no observation table in the module docstring")
    return "\n".join(lines)


#: Unit of a keyword from its name's suffix, the longest suffix first (``_n_m_s_per_rad`` before ``_per_rad``);
#: a name with none of these is dimensionless or a count.
UNIT_SUFFIXES = (
    ("_n_m_s_per_rad", "N m s/rad"),
    ("_n_m_s_per_deg", "N m s/deg"),
    ("_n_m_per_rad", "N m/rad"),
    ("_n_s_per_m", "N s/m"),
    ("_n_per_m", "N/m"),
    ("_m_per_s2", "m/s^2"),
    ("_m_per_s", "m/s"),
    ("_kg_m2", "kg m^2"),
    ("_n_m", "N m"),
    ("_n_s", "N s"),
    ("_kg", "kg"),
    ("_rad", "rad"),
    ("_deg", "deg"),
    ("_fps", "frames/s"),
    ("_m", "m"),
    ("_s", "s"),
    ("_n", "N"),
)


def unit_of(name: str) -> str:
    """The unit a keyword's name states by its suffix (:data:`UNIT_SUFFIXES`), or ``""``."""
    return next((unit for suffix, unit in UNIT_SUFFIXES if name.endswith(suffix)), "")


def _number(value: float) -> str:
    """``1e+06`` as ``1e6``, ``5e-05`` as ``5e-5``; six significant digits."""
    return re.sub(r"e([+-])0*(\d)", lambda m: "e" + ("-" if m.group(1) == "-" else "") + m.group(2), f"{value:g}")


def _value(value: object) -> str:
    if isinstance(value, str):
        return f'`"{value}"`'
    if isinstance(value, float):
        return f"`{_number(value)}`"
    return f"`{value!r}`"


def _range(low: float, high: float, low_is_open: bool) -> str:
    return f"{'(' if low_is_open else '['}{_number(low)}, {_number(high)}]"


#: The module each section's class is documented in: a field's doc refers to its names relative to it.
SECTION_MODULES = {
    "hopper": "slip_env.config",
    "controller": "slip_env.config",
    "env": "slip_env.config",
    "disturbances": "slip_env.disturbances",
}
_RELATIVE_ROLE = re.compile(r":(class|mod|meth|func|data|attr|exc):`([A-Za-z_][A-Za-z0-9_]*)`")


def meaning(doc: str, module: str) -> str:
    """A field's docstring as a table cell: its relative references qualified by ``module``, as Markdown."""
    return to_markdown(_RELATIVE_ROLE.sub(lambda m: f":{m.group(1)}:`~{module}.{m.group(2)}`", doc)).replace("|", "\\|")


def arguments_table() -> str:
    """Every ``gym.make("SlipHopper-v0", ...)`` keyword: its section, default (the Python default with
    ``configs/hopper.yaml`` applied, what a bare ``gym.make`` builds), unit (from the name's suffix), range
    (the section's bounds, or the values a text key takes) and meaning (the docstring under its field)."""
    import dataclasses

    from slip_env import config, disturbances, hopper
    from slip_model.params import field_docs

    defaults = config.load_hopper_config()
    sections = (
        ("hopper", defaults.hopper, config.HOPPER_BOUNDS),
        ("controller", defaults.controller, config.CONTROLLER_BOUNDS),
        ("env", defaults.env, config.ENV_BOUNDS),
        ("disturbances", defaults.disturbances, disturbances.DISTURBANCE_BOUNDS),
    )
    choices = {
        "integrator": config.INTEGRATORS,
        "friction_cone": config.FRICTION_CONES,
        "apex_law": config.APEX_LAWS,
        "terrain_model": disturbances.TERRAIN_MODELS,
        "field_preset": (disturbances.NO_PRESET, *disturbances.FIELD_PRESETS),
    }
    names = [f.name for _, section, _ in sections for f in dataclasses.fields(section)]
    rows = [
        "| keyword | section | default | unit | range | meaning |",
        "|---|---|---|---|---|---|",
        "| `render_mode` | | `None` | | one of " + ", ".join(_value(m) for m in hopper.RENDER_MODES)
        + ", or `None` | how the env renders (Rendering) |",
        "| `config_path` | | `None` (`configs/hopper.yaml`) | | a YAML file | the sections' values |",
        "| `normalize_actions` | | `False` | | `True` or `False` | an action space of [-1, 1] (Action Space) |",
    ]
    for section_key, section, bounds in sections:
        docs = field_docs(type(section))
        for field in dataclasses.fields(section):
            name = field.name
            # A key in more than one section is only taken as ``section.key``.
            keyword = name if names.count(name) == 1 else f"{section_key}.{name}"
            value = getattr(section, name)
            if name in bounds:
                allowed = _range(*bounds[name])
            elif name in choices:
                allowed = "one of " + ", ".join(_value(c) for c in choices[name])
            elif isinstance(value, bool):
                allowed = "`True` or `False`"
            else:
                allowed = ""
            doc = meaning(docs[name], SECTION_MODULES[section_key])
            rows.append(f"| `{keyword}` | `{section_key}` | {_value(value)} | {unit_of(name)} | {allowed} | {doc} |")
    rows.append("| `strategy` | `strategy` | `configs/paper.yaml`'s | | a mapping or a "
                "{py:class}`~slip_model.params.StrategyConfig` | the paper's touchdown strategy |")
    return "\n".join(rows)


def render() -> str:
    doc = class_docstring(SOURCE, CLASS_NAME)
    sections = split_sections(doc)
    names = [section_name(h) for h, _ in sections]
    missing = [s for s in REQUIRED_SECTIONS if s not in names]
    if missing:
        raise SystemExit(f"{SOURCE}: {CLASS_NAME} docstring lacks section(s) {', '.join(missing)}")
    out = [
        "<!-- Generated by docs/scripts/gen_env_page.py from the SlipHopperEnv docstring"
        " (slip_env/hopper.py). Edit the docstring, not this file. -->",
        "",
        "# SlipHopper-v0",
        "",
        "| | |",
        "|---|---|",
        "| Env id | `SlipHopper-v0` (`import slip_env` registers it) |",
        "| Class | {py:class}`slip_env.hopper.SlipHopperEnv` |",
        "| Action space | `Box(float32, (2,))`: leg stiffness (N/m), touchdown angle (rad); "
        "`Box(-1, 1, (2,))` with `normalize_actions=True` |",
        "| Observation space | `Box(float32, (10,))`, at the apex (table below) |",
        "| One step | one hop, apex to apex |",
        "| Reward terms | `reward_speed`, `reward_sweep`, `reward_height`, `reward_alive`, `reward_termination` |",
        "| Terminations | " + ", ".join(f"`{t.name}`" for t in _terminations()) + " |",
        "| Defaults | `configs/hopper.yaml` (robot, controller, env), `configs/paper.yaml` (strategy) |",
        "| Residual variant | `SlipHopperResidual-v0` ([the residual env](residual_env.md)) |",
        "",
    ]
    for heading, body in sections:
        name = section_name(heading)
        out.append(f"## {name}")
        out.append("")
        if heading != name:
            out.append(f"*{heading[len(name):].strip()[1:-1].strip()}*")
            out.append("")
        out.append(to_markdown(body))
        out.append("")
        if name == "Arguments":
            out.append('Every keyword: its default is what `gym.make("SlipHopper-v0")` builds (the config classes\' '
                       "defaults with `configs/hopper.yaml` applied), its unit the one its name ends in, its range "
                       "the section's bounds or the values a text key takes.")
            out.append("")
            out.append(arguments_table())
            out.append("")
        if name == "Observation Space":
            out.append("The layout, from {py:mod}`slip_model.observation`:")
            out.append("")
            out.append(observation_table())
            out.append("")
    return "\n".join(out).rstrip("\n") + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--check", action="store_true", help="compare with docs/env.md instead of writing it")
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args(argv)
    page = render()
    if args.check:
        if not args.out.exists() or args.out.read_text(encoding="utf-8") != page:
            print(f"{args.out} differs from the {CLASS_NAME} docstring: run python docs/scripts/gen_env_page.py")
            return 1
        return 0
    if not args.out.exists() or args.out.read_text(encoding="utf-8") != page:
        args.out.write_text(page, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main())
