"""Scenario files: every kind of mistake gives one ScenarioError naming file, line, path, value
and what is allowed; valid files give the expected scene groups."""

from __future__ import annotations

import atexit
import copy
import pickle
import shutil
import tempfile
import textwrap
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pipeline.scenes.issues import HIDDEN, MISSING, ScenarioError
from pipeline.scenes.loading import load_scenario, load_scenario_text
from pipeline.scenes.model import Scene, rules_touching, scale_problem
from pipeline.scenes.scenario import Member, Scenario, SceneGroup

VALID = """\
scenes:
  s:
    chain: {grains: 10}
    method: {integrator: gear4, dt: 1.0e-3}
    stop: {time: 5}
"""


def write(tmp_path: Path, text: str, name: str = "fig.yaml") -> Path:
    """Write dedented ``text`` to ``tmp_path / name``."""
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def error_of(path: Path) -> ScenarioError:
    """The ScenarioError raised loading ``path``."""
    with pytest.raises(ScenarioError) as info:
        load_scenario(path)
    return info.value


def check(
    err: ScenarioError,
    *,
    file: Path | str,
    path: str,
    line: int | None,
    allowed: str,
    value: Any = ...,
) -> None:
    """``err`` has an issue at ``path`` with these attributes, and its message names them."""
    issues = [i for i in err.issues if i.path == path]
    assert issues, f"no issue at {path!r} in:\n{err}"
    issue = issues[0]
    assert issue.file == str(file)
    assert issue.line == line
    assert allowed in issue.allowed
    if value is not ...:
        assert issue.value == value or issue.value is value
    text = str(err)
    assert f"{file}:{line}:" in text if line else str(file) in text
    assert path in text and allowed in text
    if len(err.issues) == 1:
        assert (err.file, err.path, err.line, err.allowed) == (str(file), path, line, issue.allowed)
        assert "\n" not in text


# ------------------------------------------------------------------------------------------
# Bad files
# ------------------------------------------------------------------------------------------


def test_unknown_top_level_key(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "scene: {}\n")
    err = error_of(f)
    check(
        err, file=f, path="scene", line=6, value={}, allowed="unknown key; allowed keys are: extends, title"
    )
    assert str(err).startswith(f"{f}:6: scene = {{}}: not allowed; unknown key")


def test_unknown_key_in_scene(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    stopp: {time: 5}\n")
    err = error_of(f)
    check(
        err,
        file=f,
        path="scenes.s.stopp",
        line=6,
        value={"time": 5},
        allowed="unknown key; allowed keys are: description, chain, strikers",
    )
    assert "sweep" in err.allowed and "name" not in err.allowed.split(": ")[1].split(", ")


def test_unknown_key_nested_in_record(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    record:\n      peaks: {contacts: chain, treshold: 0.1}\n")
    err = error_of(f)
    check(
        err,
        file=f,
        path="scenes.s.record.peaks.treshold",
        line=7,
        value=0.1,
        allowed="unknown key; allowed keys are: contacts, threshold",
    )


def test_wrong_type(tmp_path: Path) -> None:
    f = write(tmp_path, VALID.replace("grains: 10", "grains: ten"))
    check(
        error_of(f), file=f, path="scenes.s.chain.grains", line=3, value="ten", allowed="must be an integer"
    )


def test_exponent_without_dot_is_a_float_and_dates_are_strings(tmp_path: Path) -> None:
    f = write(tmp_path, VALID.replace("dt: 1.0e-3", "dt: 1e-3") + "    description: 2003-06-01\n")
    scene = load_scenario(f).groups["s"].base
    assert scene.method.dt == 1e-3 and scene.description == "2003-06-01"
    assert isinstance(yaml.safe_load("x: 1e-3")["x"], str)  # the global SafeLoader is untouched


def test_n_below_one(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    law: {P: 10,\n          n: 0.5}\n")
    err = error_of(f)
    check(err, file=f, path="scenes.s.law.n", line=7, value=0.5, allowed="must be >= 1")
    assert str(err) == f"{f}:7: scenes.s.law.n = 0.5: not allowed; must be >= 1"


def test_negative_gap(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    strikers:\n      count: 3\n      gaps:\n        - 0.1\n        - -0.2\n")
    check(error_of(f), file=f, path="scenes.s.strikers.gaps.1", line=10, value=-0.2, allowed="must be >= 0")


@pytest.mark.parametrize("dt", ["0", "-1.0e-3"])
def test_dt_not_positive(tmp_path: Path, dt: str) -> None:
    f = write(tmp_path, VALID.replace("dt: 1.0e-3", f"dt: {dt}"))
    check(error_of(f), file=f, path="scenes.s.method.dt", line=4, value=float(dt), allowed="must be > 0")


@pytest.mark.parametrize("method", ["{dt: 0.1, dt_natural: 0.01}", "{integrator: verlet}"])
def test_dt_and_dt_natural_both_or_neither(tmp_path: Path, method: str) -> None:
    f = write(tmp_path, VALID.replace("{integrator: gear4, dt: 1.0e-3}", method))
    err = error_of(f)
    check(
        err, file=f, path="scenes.s.method", line=4, allowed="give exactly one of dt (absolute) or dt_natural"
    )
    assert err.value == yaml.safe_load(method)


def test_more_gaps_than_strikers(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    strikers: {count: 2, gaps: [0.1, 0.2]}\n")
    check(
        error_of(f),
        file=f,
        path="scenes.s.strikers.gaps",
        line=6,
        value=[0.1, 0.2],
        allowed="gaps has 2 entries but 2 strikers need 1",
    )


def test_record_of_missing_contact(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    record:\n      peaks:\n        contacts: [0, 10]\n")
    err = error_of(f)
    check(
        err,
        file=f,
        path="scenes.s.record.peaks.contacts",
        line=8,
        value=[0, 10],
        allowed="contact 10 does not exist; with 1 striker(s) and 10 grains the contacts are 0..9",
    )
    assert not err.allowed.startswith("record.peaks.contacts")


def test_front_contact_beyond_chain(tmp_path: Path) -> None:
    f = write(
        tmp_path, VALID.replace("stop: {time: 5}", "stop: {front_contact: 10}") + "    record: {peaks: {}}\n"
    )
    check(
        error_of(f),
        file=f,
        path="scenes.s.stop.front_contact",
        line=5,
        value=10,
        allowed="stop.front_contact 10 does not exist: the chain of 10 grains has contacts 0..9",
    )


def test_unknown_integrator(tmp_path: Path) -> None:
    f = write(tmp_path, VALID.replace("gear4", "leapfrog"))
    check(
        error_of(f),
        file=f,
        path="scenes.s.method.integrator",
        line=4,
        value="leapfrog",
        allowed="must be one of 'gear4', 'verlet', 'rkn4', 'bm4', 'dop853' or 'lammps'",
    )


def test_missing_required_key(tmp_path: Path) -> None:
    f = write(tmp_path, VALID.replace("    stop: {time: 5}\n", ""))
    err = error_of(f)
    check(err, file=f, path="scenes.s.stop", line=2, value=MISSING, allowed="required")
    assert str(err).startswith(f"{f}:2: scenes.s.stop: missing; required")


def test_union_value_fitting_no_branch(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    record: {peaks: {contacts: 7}}\n")
    err = error_of(f)
    check(
        err,
        file=f,
        path="scenes.s.record.peaks.contacts",
        line=6,
        value=7,
        allowed="must be one of 'all', 'chain' or a list of integers or a mapping with keys: first, last",
    )
    assert len(err.issues) == 1


def test_union_value_fitting_one_branch(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    record: {peaks: {contacts: [1, x]}}\n")
    err = error_of(f)
    check(
        err, file=f, path="scenes.s.record.peaks.contacts.1", line=6, value="x", allowed="must be an integer"
    )
    assert len(err.issues) == 1


def test_duplicate_key(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    law: {n: 1.5}\n    law: {n: 2.5}\n")
    check(
        error_of(f),
        file=f,
        path="scenes.s.law",
        line=7,
        value={"n": 2.5},
        allowed="duplicate key 'law' (first given at line 6)",
    )


def test_yaml_syntax_error(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    law: {n: 1.5\n    record: {}\n")
    err = error_of(f)
    assert err.path == "" and err.file == str(f)
    assert err.line == 7 and "must be valid YAML" in err.allowed
    assert err.value is HIDDEN  # the line's text is not quoted: the file may be anything
    assert str(err).startswith(f"{f}:7: not allowed; must be valid YAML") and "record" not in str(err)


def test_python_tag_refused(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    description: !!python/object/apply:os.system ['echo pwned']\n")
    check(
        error_of(f),
        file=f,
        path="scenes.s.description",
        line=6,
        value="!!python/object/apply:os.system",
        allowed="YAML tags are not allowed",
    )


def test_alias_bomb_refused(tmp_path: Path) -> None:
    lines = ["a0: &a0 [x, x, x, x, x, x, x, x, x]"]
    lines += [f"a{i}: &a{i} [*a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}, *a{i - 1}]" for i in range(1, 12)]
    f = write(tmp_path, "\n".join(lines) + "\n")
    err = error_of(f)
    assert err.file == str(f) and "document too large" in err.allowed


def test_missing_file(tmp_path: Path) -> None:
    f = tmp_path / "none.yaml"
    check(error_of(f), file=f, path="", line=None, value=str(f), allowed="must be a readable UTF-8 file")


def test_top_level_not_a_mapping(tmp_path: Path) -> None:
    f = write(tmp_path, "- 1\n- 2\n")
    check(error_of(f), file=f, path="", line=1, value=HIDDEN, allowed="the file must be a mapping")


def test_scenes_missing(tmp_path: Path) -> None:
    f = write(tmp_path, "title: nothing\n")
    check(error_of(f), file=f, path="scenes", line=1, value=MISSING, allowed="required")


def test_scenes_not_a_mapping(tmp_path: Path) -> None:
    f = write(tmp_path, "title: x\nscenes: [a, b]\n")
    check(
        error_of(f),
        file=f,
        path="scenes",
        line=2,
        value=["a", "b"],
        allowed="must be a mapping of scene name",
    )


def test_defaults_only_file_loads(tmp_path: Path) -> None:
    f = write(tmp_path, "title: Paper defaults\ndefaults: {chain: {grains: 5}}\nscenes: {}\n")
    sc = load_scenario(f)
    assert sc.title == "Paper defaults" and sc.groups == {}


def test_extends_cycle(tmp_path: Path) -> None:
    write(tmp_path, "extends: b.yaml\ndefaults: {}\n", "a.yaml")
    b = write(tmp_path, "defaults: {}\nextends: a.yaml\n", "b.yaml")
    f = write(tmp_path, "extends: a.yaml\n" + VALID)
    check(
        error_of(f),
        file=b,
        path="extends",
        line=2,
        value="a.yaml",
        allowed="extends cycle (a.yaml -> b.yaml -> a.yaml)",
    )


def test_extends_self(tmp_path: Path) -> None:
    f = write(tmp_path, "extends: fig.yaml\n" + VALID)
    check(error_of(f), file=f, path="extends", line=1, value="fig.yaml", allowed="extends cycle")


def test_extends_missing_file(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "extends: nowhere.yaml\n")
    check(
        error_of(f),
        file=f,
        path="extends",
        line=6,
        value="nowhere.yaml",
        allowed="must name a readable scenario file",
    )
    assert "nowhere.yaml: it does not exist" in str(error_of(f))


def test_error_in_extended_defaults_points_there(tmp_path: Path) -> None:
    paper = write(tmp_path, "defaults:\n  law: {n: 0.5}\n", "paper.yaml")
    f = write(tmp_path, "extends: paper.yaml\n" + VALID)
    check(error_of(f), file=paper, path="scenes.s.law.n", line=2, value=0.5, allowed="must be >= 1")


@pytest.mark.parametrize(
    ("sweep_path", "allowed"),
    [
        ("law.m", "law has no field m; its fields are: P, n"),
        ("strikers.gapz.0", "strikers has no field gapz"),
        ("record", "record is a mapping with keys"),
        ("strikers.gaps.x", "has no field x; it is a list"),
        ("name", "name cannot be swept"),
    ],
)
def test_sweep_path_does_not_exist(tmp_path: Path, sweep_path: str, allowed: str) -> None:
    f = write(tmp_path, VALID + f"    sweep:\n      - {{dim: x, path: {sweep_path}, values: [1, 2]}}\n")
    check(error_of(f), file=f, path="scenes.s.sweep.0.path", line=7, value=sweep_path, allowed=allowed)


def test_zipped_axes_of_unequal_length(tmp_path: Path) -> None:
    f = write(
        tmp_path,
        VALID
        + "    sweep:\n"
        + "      - {dim: g, path: strikers.velocity, values: [1, 2, 3]}\n"
        + "      - {dim: g, path: stop.time, linspace: [1, 2, 4]}\n",
    )
    check(
        error_of(f),
        file=f,
        path="scenes.s.sweep.1",
        line=8,
        value=4,
        allowed="axes of dim 'g' are zipped and must have equal lengths; sweep.0 has 3 values",
    )


@pytest.mark.parametrize(
    ("axis", "key", "allowed"),
    [
        ("{dim: time, path: stop.time, values: [1]}", "dim", "clashes with a physics dimension"),
        ("{dim: 2x, path: stop.time, values: [1]}", "dim", "must be an identifier"),
        ("{dim: x, path: stop.time, values: [1], linspace: [1, 2, 3]}", "linspace", "exactly one of values"),
        ("{dim: x, path: stop.time, logspace: [1, 2]}", "logspace", "must be [start, stop, num]"),
        ("{dim: x, path: stop.time, values: []}", "values", "non-empty list"),
        ("{dim: x, path: stop.time, value: [1]}", "value", "unknown key"),
    ],
)
def test_bad_sweep_axis(tmp_path: Path, axis: str, key: str, allowed: str) -> None:
    f = write(tmp_path, VALID + f"    sweep:\n      - {axis}\n")
    check(error_of(f), file=f, path=f"scenes.s.sweep.0.{key}", line=7, allowed=allowed)


def test_sweep_member_error_names_the_member(tmp_path: Path) -> None:
    f = write(
        tmp_path,
        VALID
        + "    strikers: {count: 2}\n"
        + "    sweep:\n"
        + "      - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.1, -0.3]}\n",
    )
    err = error_of(f)
    check(err, file=f, path="scenes.s[gap=-0.3].strikers.gaps.0", line=8, value=-0.3, allowed="must be >= 0")
    assert len(err.issues) == 1


def test_a_swept_value_breaking_a_rule_across_parts_in_some_members_names_them(tmp_path: Path) -> None:
    """The loader checks a member only on the rules across parts that its swept values enter
    (the base scene passed them all); a member that breaks one is still named with its value."""
    f = write(
        tmp_path,
        """\
        scenes:
          s:
            chain: {grains: 10}
            method: {integrator: gear4, dt_natural: 1.0e-3}
            stop: {front_contact: 5, time: 50}
            record: {peaks: {contacts: chain}}
            sweep:
              - {dim: front, path: stop.front_contact, values: [3, 12, 5]}
              - {dim: v0, path: strikers.velocity, values: [1.0, 1.0e+300]}
        """,
    )
    err = error_of(f)
    check(
        err,
        file=f,
        path="scenes.s[front=12,v0=1.0].stop.front_contact",
        line=8,
        value=12,
        allowed="stop.front_contact 12 does not exist: the chain of 10 grains has contacts 0..9",
    )
    check(
        err,
        file=f,
        path="scenes.s[front=3,v0=1e+300].strikers.velocity",
        line=9,
        value=1e300,
        allowed="natural scales are out of floating-point range (they overflow); choose values nearer "
        "the paper's (v0 = 1, P = 10, m = 1) (and 2 more members)",
    )
    assert len(err.issues) == 2


@pytest.mark.parametrize(
    ("paths", "rules"),
    [
        ([("strikers", "gaps", 0)], []),
        ([("tolerance", "energy"), ("description",)], []),
        ([("strikers", "velocity")], [scale_problem]),
        ([("law",)], [scale_problem]),
        ([("stop", "front_contact")], ["_front_problem"]),
        ([("stop", "time")], ["_late_samples_problem"]),
        ([("record", "energy", "window")], ["_late_samples_problem", "_selections_problem"]),
        ([("record", "peaks", "contacts")], ["_front_problem", "_selections_problem"]),
        (
            [("record",)],
            ["_front_problem", "_late_samples_problem", "_fields_problem", "_selections_problem"],
        ),
        ([("strikers", "count")], [scale_problem, "_front_problem", "_selections_problem"]),
        ([("strikers",)], [scale_problem, "_front_problem", "_selections_problem"]),
    ],
)
def test_rules_touching_a_sweep(paths: list[tuple[Any, ...]], rules: list[Any]) -> None:
    """A swept path selects the rules across parts that read a value at, under or above it."""
    names = [r if isinstance(r, str) else r.__name__ for r in rules]
    assert [r.check.__name__ for r in rules_touching(paths)] == names


def test_several_errors_in_one_message(tmp_path: Path) -> None:
    f = write(tmp_path, VALID.replace("grains: 10", "grains: 0") + "  t:\n    chain: {grains: 1}\n")
    err = error_of(f)
    lines = str(err).splitlines()
    assert lines[0] == f"3 problems in {f}:"
    assert len(lines) == 4
    assert {i.path for i in err.issues} == {"scenes.s.chain.grains", "scenes.t.method", "scenes.t.stop"}
    assert err.path == "scenes.s.chain.grains" and err.line == 3


def test_error_pickles(tmp_path: Path) -> None:
    err = error_of(write(tmp_path, VALID.replace("gear4", "x")))
    again = pickle.loads(pickle.dumps(err))
    assert str(again) == str(err) and again.path == err.path


# ------------------------------------------------------------------------------------------
# Valid files
# ------------------------------------------------------------------------------------------


def test_valid_file_with_defaults_extends_and_crossed_sweep(tmp_path: Path) -> None:
    write(
        tmp_path,
        """\
        defaults:
          law: {P: 10, n: 1.5}
          method: {integrator: gear4, dt: 1e-4}
          tolerance: {energy: 1e-5}
        """,
        "paper.yaml",
    )
    f = write(
        tmp_path,
        """\
        extends: paper.yaml
        title: "Fig. 4: secondary soliton"
        defaults:
          chain: {grains: 50}
          law: {n: 2.0}
        scenes:
          single:
            stop: {time: 40}
          touching:
            strikers: {count: 2}
            stop: {time: 40}
            record: {peaks: {contacts: chain}}
            sweep:
              - {dim: gap, path: strikers.gaps.0, values: [0.0, 0.1, 0.2]}
              - {dim: gap, path: stop.time, values: [40, 50, 60]}
              - {dim: v0, path: strikers.velocity, logspace: [-4, 0, 2]}
        """,
    )
    sc = load_scenario(f)
    assert isinstance(sc, Scenario)
    assert sc.file == f and sc.title == "Fig. 4: secondary soliton"
    assert list(sc.groups) == ["single", "touching"]

    single = sc.groups["single"]
    assert single.dims == {} and single.base is not None
    assert single.members == [Member({}, single.base)]
    s = single.base
    assert s.name == "single" and s.chain.grains == 50 and s.law.P == 10 and s.law.n == 2.0
    assert s.method.integrator == "gear4" and s.method.dt == 1e-4 and s.tolerance.energy == 1e-5

    g = sc.groups["touching"]
    assert isinstance(g, SceneGroup) and g.name == "touching"
    assert g.dims == {"gap": [0.0, 0.1, 0.2], "v0": [1e-4, 1.0]}
    assert g.base is not None and g.base.strikers.gaps == ()
    assert [m.coords for m in g.members] == [
        {"gap": gap, "v0": v0} for gap in (0.0, 0.1, 0.2) for v0 in (1e-4, 1.0)
    ]
    names = [m.scene.name for m in g.members]
    assert names[:2] == ["touching[gap=0.0,v0=0.0001]", "touching[gap=0.0,v0=1.0]"]
    assert names[-1] == "touching[gap=0.2,v0=1.0]"
    for m in g.members:
        assert isinstance(m.scene, Scene)
        assert m.scene.strikers.gaps == (m.coords["gap"],)
        assert m.scene.strikers.velocity == pytest.approx(m.coords["v0"])
        assert m.scene.stop.time == {0.0: 40, 0.1: 50, 0.2: 60}[m.coords["gap"]]
        assert m.scene.law.n == 2.0 and m.scene.method.dt == 1e-4 and m.scene.chain.grains == 50


def test_gap_sweep_fills_missing_gaps(tmp_path: Path) -> None:
    f = write(
        tmp_path,
        VALID
        + "    strikers: {count: 4}\n"
        + "    sweep:\n"
        + "      - {dim: d23, path: strikers.gaps.1, linspace: [0, 1, 3]}\n",
    )
    g = load_scenario(f).groups["s"]
    assert [m.scene.strikers.gaps for m in g.members] == [(0.0, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 1.0, 0.0)]


def test_int_sweep_gives_ints(tmp_path: Path) -> None:
    f = write(tmp_path, VALID + "    sweep:\n      - {dim: N, path: chain.grains, linspace: [10, 30, 3]}\n")
    g = load_scenario(f).groups["s"]
    assert g.dims == {"N": [10, 20, 30]} and g.members[0].scene.name == "s[N=10]"


def test_load_text_with_base_dir(tmp_path: Path) -> None:
    write(tmp_path, "defaults: {chain: {grains: 7}}\n", "base.yaml")
    text = VALID.replace("    chain: {grains: 10}\n", "")
    sc = load_scenario_text("extends: base.yaml\n" + text, file="mem.yaml", base_dir=tmp_path)
    assert sc.groups["s"].base.chain.grains == 7 and sc.file == Path("mem.yaml")


def test_anchors_and_merge_keys(tmp_path: Path) -> None:
    f = write(
        tmp_path,
        """\
        scenes:
          a: &a
            chain: {grains: 10}
            method: {dt: 0.1}
            stop: {time: 5}
          b:
            <<: *a
            chain: {grains: 20}
        """,
    )
    sc = load_scenario(f)
    assert sc.groups["a"].base.chain.grains == 10 and sc.groups["b"].base.chain.grains == 20
    assert sc.groups["b"].base.method.dt == 0.1


# ------------------------------------------------------------------------------------------
# Property-based: anything either loads or raises ScenarioError
# ------------------------------------------------------------------------------------------

_BASE_DIR = Path(tempfile.mkdtemp(prefix="scenario-test-"))  # hypothesis tests cannot use tmp_path
atexit.register(shutil.rmtree, _BASE_DIR, True)
(_BASE_DIR / "paper.yaml").write_text("defaults: {law: {n: 1.5}, method: {dt: 1.0e-3}}\n")
(_BASE_DIR / "loop.yaml").write_text("extends: loop.yaml\n")

VALID_DOC: dict[str, Any] = {
    "extends": "paper.yaml",
    "title": "t",
    "defaults": {"chain": {"grains": 20}, "method": {"integrator": "gear4"}},
    "scenes": {
        "s": {
            "strikers": {"count": 2, "gaps": [0.1]},
            "stop": {"time": 5, "front_contact": 8},
            "record": {
                "peaks": {"contacts": [0, 5, 8], "threshold": 1e-3},
                "fields": [
                    {"quantity": "velocity", "at": {"first": -2, "last": 3}, "every": 0.5, "window": [0, 2]}
                ],
                "energy": {"every": 1},
                "profiles": {"times": [1, 2]},
            },
            "sweep": [
                {"dim": "gap", "path": "strikers.gaps.0", "values": [0.0, 0.5]},
                {"dim": "v", "path": "strikers.velocity", "logspace": [-2, 0, 2]},
            ],
        }
    },
}

scalars = (
    st.none()
    | st.booleans()
    | st.integers(-(10**6), 10**6)
    | st.floats(allow_nan=True, allow_infinity=True)
    | st.text(max_size=12)
    | st.sampled_from(
        ["chain", "all", "gear4", "law.n", "strikers.gaps.0", "paper.yaml", "loop.yaml", "1e-4"]
    )
)
keys = st.text(max_size=10) | st.sampled_from(list(VALID_DOC) + ["chain", "law", "n", "sweep", "dim", "path"])
documents = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(keys, inner, max_size=4),
    max_leaves=25,
)


def _paths(doc: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every key path in a plain document."""
    out = [prefix]
    if isinstance(doc, dict):
        for k, v in doc.items():
            out.extend(_paths(v, (*prefix, k)))
    elif isinstance(doc, list):
        for i, v in enumerate(doc):
            out.extend(_paths(v, (*prefix, i)))
    return out


def _mutate(doc: Any, path: tuple[Any, ...], delete: bool, new: Any) -> Any:
    """``doc`` with the value at ``path`` deleted or replaced by ``new``."""
    if not path:
        return new
    parent = doc
    for comp in path[:-1]:
        parent = parent[comp]
    if delete:
        del parent[path[-1]]
    else:
        parent[path[-1]] = new
    return doc


def _loads_or_scenario_error(text: str) -> None:
    try:
        sc = load_scenario_text(text, file="prop.yaml", base_dir=_BASE_DIR)
    except ScenarioError as err:
        assert str(err) and err.issues
    else:
        assert isinstance(sc, Scenario)


def test_valid_doc_is_valid() -> None:
    sc = load_scenario_text(yaml.safe_dump(VALID_DOC), base_dir=_BASE_DIR)
    assert len(sc.groups["s"].members) == 4


_FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@_FAST
@given(documents, st.sampled_from(["raw", "scenes", "scene"]))
def test_random_documents(doc: Any, where: str) -> None:
    if where == "scenes":
        doc = {"scenes": doc}
    elif where == "scene":
        doc = {"scenes": {"s": doc}}
    _loads_or_scenario_error(yaml.safe_dump(doc))


@_FAST
@given(st.data())
def test_mutated_valid_documents(data: st.DataObject) -> None:
    doc = copy.deepcopy(VALID_DOC)
    for _ in range(data.draw(st.integers(1, 3))):
        path = data.draw(st.sampled_from(_paths(doc)))
        delete = bool(path) and data.draw(st.booleans())
        doc = _mutate(doc, path, delete, None if delete else data.draw(documents))
    _loads_or_scenario_error(yaml.safe_dump(doc))


@_FAST
@given(
    st.text(max_size=200) | st.sampled_from(["a: &x [*x]", "a: !!set {b}", "? [a]\n: 1", "a: 1\n---\nb: 2"])
)
def test_random_text(text: str) -> None:
    _loads_or_scenario_error(text)


SMALL_DEFAULTS = "defaults:\n  chain: {grains: 20}\n  method: {integrator: bm4, dt_natural: 0.02}\n"


@pytest.mark.parametrize(
    ("body", "path", "allowed"),
    [
        ('chain: {grains: "20"}', "scenes.s.chain.grains", "is a number in quotes"),
        ("law: {n: '1.5'}", "scenes.s.law.n", "is a number in quotes"),
        ('strikers: {velocity: ["1", 2]}', "scenes.s.strikers.velocity", "is a number in quotes"),
        ("record: {energy: {every: 0.1, window: [5, 1]}}", "scenes.s.record.energy.window", "must be after"),
        (
            "record: {energy: {every: 0.1, window: [50, 60]}}",
            "scenes.s.record.energy.window",
            "after stop.time 5",
        ),
        (
            "record: {fields: [{quantity: velocity, every: 0.1, window: [6, 9]}]}",
            "scenes.s.record.fields",
            "record.fields (velocity).window starts at 6.0, after stop.time 5",
        ),
    ],
    ids=["quoted int", "quoted float", "quoted in a list", "window reversed", "energy late", "field late"],
)
def test_quoted_numbers_and_windows_nothing_would_sample_are_refused(
    tmp_path: Path, body: str, path: str, allowed: str
) -> None:
    """A quoted number is a text (YAML's reading), not silently the number; a sampling window
    must end after it starts and start before the run's end, as profile times must."""
    f = write(tmp_path, f"{SMALL_DEFAULTS}scenes:\n  s:\n    stop: {{time: 5}}\n    {body}\n")
    err = error_of(f)
    assert any(i.path.startswith(path) and allowed in i.allowed for i in err.issues), str(err)


def test_sweep_values_equal_as_numbers_are_one_value(tmp_path: Path) -> None:
    """``values: [1, 1.0]`` would run the same member twice under two names: refused."""
    f = write(
        tmp_path,
        f"{SMALL_DEFAULTS}scenes:\n  s:\n    stop: {{time: 5}}\n    sweep:\n"
        "      - {dim: v, path: strikers.velocity, values: [1, 1.0]}\n",
    )
    check(error_of(f), file=f, path="scenes.s.sweep.0", line=8, allowed="1 and 1.0 are one value")
