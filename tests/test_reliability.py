"""Hostile input and faults: each gets a clear answer, none a hang, a huge allocation, a
traceback or the contents of a file that is not a scenario file."""

from __future__ import annotations

import os
import textwrap
import threading
import time
from pathlib import Path

import pytest

from pipeline.scenes.issues import HIDDEN
from pipeline.scenes.loading import MAX_FILE_BYTES, ScenarioError, load_scenario
from pipeline.scenes.yaml_source import MAX_WRITTEN_NODES
from pipeline.workflow import stages

PAPER = stages.FIGURES / "paper.yaml"
SECRET = "hunter2-s3cr3t"


def scene_file(tmp_path: Path, body: str, name: str = "s.yaml", extends: str | Path = PAPER) -> Path:
    """A scenario file extending ``extends`` with one scene ``s`` of the given (indented) body."""
    path = tmp_path / name
    text = f"extends: {extends}\nscenes:\n  s:\n" + textwrap.indent(textwrap.dedent(body), "    ")
    path.write_text(text)
    return path


def load_error(path: Path, within: float = 10.0) -> ScenarioError:
    """The ScenarioError of loading ``path``, which must come within ``within`` seconds."""
    box: dict[str, BaseException] = {}

    def target() -> None:
        try:
            load_scenario(path)
        except BaseException as exc:  # noqa: BLE001 -- handed to the test thread
            box["exc"] = exc

    t0 = time.perf_counter()
    worker = threading.Thread(target=target, daemon=True)
    worker.start()
    worker.join(within)
    assert not worker.is_alive(), f"loading {path} took more than {within} s"
    assert isinstance(box.get("exc"), ScenarioError), box.get("exc")
    assert time.perf_counter() - t0 < within
    return box["exc"]  # type: ignore[return-value]


# ------------------------------------------------------------------------------ reading limits


def test_a_named_pipe_is_refused_without_opening_it(tmp_path: Path) -> None:
    fifo = tmp_path / "x.yaml"
    os.mkfifo(fifo)
    err = load_error(fifo, within=5)
    assert "named pipe" in str(err)
    assert "named pipe" in str(load_error(scene_file(tmp_path, "stop: {time: 1}\n", extends=fifo)))


@pytest.mark.parametrize(("target", "kind"), [("{tmp}", "a directory"), ("/dev/zero", "character device")])
def test_extends_names_what_the_target_is(tmp_path: Path, target: str, kind: str) -> None:
    f = scene_file(tmp_path, "stop: {time: 1}\n", extends=target.format(tmp=tmp_path))
    err = load_error(f)
    assert err.path == "extends" and err.line == 1 and kind in str(err) and "does not exist" not in str(err)


def test_file_size_is_capped_before_parsing(tmp_path: Path) -> None:
    big = tmp_path / "big.yaml"
    big.write_text("scenes: {}\ntitle: '" + "x" * MAX_FILE_BYTES + "'\n")
    assert "at most" in str(load_error(big, within=2))


def test_node_count_is_capped_while_parsing(tmp_path: Path) -> None:
    many = tmp_path / "many.yaml"
    many.write_text("scenes: {}\ntitle: [" + ",".join(["0"] * (MAX_WRITTEN_NODES * 3)) + "]\n")
    assert many.stat().st_size < MAX_FILE_BYTES
    err = load_error(many, within=6)
    assert "document too large" in str(err) and err.line == 2


def test_sweep_index_is_bounded_by_its_list(tmp_path: Path) -> None:
    f = scene_file(
        tmp_path,
        """\
        stop: {time: 1}
        sweep:
          - {dim: g, path: strikers.gaps.99999999999, values: [0.1]}
        """,
    )
    err = load_error(f, within=2)
    assert err.path == "scenes.s.sweep.0.path" and "has no entry 99999999999" in str(err)
    ok = scene_file(
        tmp_path,
        """\
        strikers: {count: 3}
        stop: {time: 1}
        sweep:
          - {dim: g, path: strikers.gaps.1, values: [0.1, 0.2]}
        """,
        name="ok.yaml",
    )
    gaps = [m.scene.strikers.gaps for m in load_scenario(ok).groups["s"].members]
    assert gaps == [(0.0, 0.1), (0.0, 0.2)]


# ------------------------------------------------------------------- no contents of other files


@pytest.mark.parametrize(
    "contents",
    [
        f"root:x:0:0:{SECRET}:/root:/bin/bash\ndaemon:x:1:1::/usr/sbin\n",  # a password file
        f"PASSWORD: {SECRET}\nTOKEN: {SECRET}\n",  # a YAML mapping of secrets
        f"KEY={SECRET}\x00PATH=/bin\x00",  # /proc/self/environ
        f"a: [{SECRET}\n  b: {{\n",  # broken YAML
    ],
)
def test_extends_of_a_non_scenario_file_quotes_nothing_of_it(tmp_path: Path, contents: str) -> None:
    secret = tmp_path / "secret.txt"
    secret.write_text(contents)
    err = load_error(scene_file(tmp_path, "stop: {time: 1}\n", extends=secret))
    text = str(err)
    assert err.path == "extends" and "not a" in text and "contents are not shown" in text
    for word in (SECRET, "PASSWORD", "root:x", "KEY="):
        assert word not in text
    direct = tmp_path / "direct.yaml"  # the same text given as the scenario file itself
    direct.write_text(contents)
    assert SECRET not in str(load_error(direct)) and "PASSWORD" not in str(load_error(direct))


def test_a_syntax_error_names_the_line_without_its_text(tmp_path: Path) -> None:
    f = tmp_path / "bad.yaml"
    f.write_text(f"scenes: {{}}\ntitle: [{SECRET}\n")
    err = load_error(f)
    assert err.value is HIDDEN and SECRET not in str(err) and "must be valid YAML" in str(err)


# ----------------------------------------------------------------------- physical range, types


@pytest.mark.parametrize(
    ("body", "path", "words"),
    [
        ("strikers: {velocity: 1.0e-300}\nstop: {time: 5}\n", "strikers.velocity", "floating-point range"),
        ("strikers: {velocity: 1.0e308}\nstop: {time: 5}\n", "strikers.velocity", "overflow"),
        ("strikers: {velocity: 1.0e-200}\nstop: {time: 5}\n", "strikers.velocity", "A = 0"),
        ("chain: {grains: true}\nstop: {time: 5}\n", "chain.grains", "true or false"),
        ("strikers: {count: false}\nstop: {time: 5}\n", "strikers.count", "true or false"),
        ("stop: {time: 5}\nrecord: {peaks: {contacts: [true, false]}}\n", "record.peaks.contacts", "true"),
    ],
)
def test_out_of_range_and_boolean_numbers_are_bad_input(
    tmp_path: Path, body: str, path: str, words: str
) -> None:
    err = load_error(scene_file(tmp_path, body))
    assert err.path == f"scenes.s.{path}" and words in str(err), str(err)


def test_a_boolean_where_a_boolean_belongs_is_kept(tmp_path: Path) -> None:
    f = scene_file(tmp_path, "chain: {grains: 5}\nstop: {time: 1}\nrecord: {final_state: true}\n")
    assert load_scenario(f).groups["s"].members[0].scene.record.final_state is True
