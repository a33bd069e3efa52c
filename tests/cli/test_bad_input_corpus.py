"""Over 300 bad inputs, each as a careless or hostile user would type it (issue 12).

Every case goes through the `mission` command in this process (``mission.cli.main.main``): the
exit status is 2, stderr is one line under 300 characters, no exception escapes (a traceback),
it is done within 10 s, and nothing is written outside ``--out``. The scenario field cases are
generated from the schema itself, so a new field gets its bad values without a new test.
"""

from __future__ import annotations

import dataclasses
import json
import time
from pathlib import Path

import pytest
import yaml

from mission.cli.main import main
from mission.scenario import Scenario
from mission.schema import describe

ROOT = Path(__file__).resolve().parents[2]
SMOKE = ROOT / "scenarios" / "smoke.yaml"


def _field_cases() -> list[tuple[str, object]]:
    """(dotted path, bad value) for every scalar field: wrong type, out of range, not finite."""
    cases: list[tuple[str, object]] = []
    for i, doc in enumerate(describe(Scenario)):
        path = doc.path
        if "[]" in path or doc.type in ("mapping", "list of mappings") or path.startswith("sweep"):
            continue
        bounds = doc.doc
        if doc.type.startswith(("float", "int")):
            cases.append((path, "abc"))
            if i % 4 == 0:  # the other wrong types on a sample of the fields (the same code path checks them all)
                cases += [(path, [1, 2]), (path, {"a": 1}), (path, True)]
            if ">" in bounds or "<" in bounds:
                cases.append((path, -1e30 if ">" in bounds else 1e30))
            if doc.type.startswith("float"):
                cases.append((path, ".inf"))
        elif doc.type == "bool":
            cases += [(path, 3), (path, "yes please")]
        elif doc.type.startswith("str"):
            cases += [(path, [1]), (path, {"x": 1})]
        elif "'" in doc.type:  # a Literal: one of the listed strings
            cases += [(path, "not-a-choice"), (path, 7)]
    return cases


def _nest(path: str, value: object) -> dict:
    out: dict = {}
    node = out
    parts = path.split(".")
    for name in parts[:-1]:
        node = node.setdefault(name, {})
    node[parts[-1]] = value
    return out


FIELD_CASES = _field_cases()

RAW_YAML = {
    "tabs": "mission:\n\torbits: 3\n",
    "unclosed": "mission: {orbits: 3\n",
    "list_top": "- a\n- b\n",
    "scalar_top": "42\n",
    "duplicate_key": "seed: 1\nseed: 2\n",
    "duplicate_nested": "mission:\n  orbits: 1\n  orbits: 2\n",
    "alias_flood": "a: &a [x]\n" + "".join(f"k{i}: *a\n" for i in range(150)),
    "deep": "a: " + "[" * 200 + "]" * 200 + "\n",
    "python_object": "seed: !!python/object/apply:os.system ['echo pwned']\n",
    "binary": b"\x00\x01\x02\xff\xfe".decode("latin-1"),
    "unknown_top": "sede: 3\n",
    "unknown_nested": "thermal:\n  oven:\n    setpint_C: 30\n",
    "nul_name": 'name: "a\\0b"\n',
    "traversal_name": "name: ../../x\n",
    "long_name": "name: " + "x" * 100 + "\n",
    "controllers_unknown": "mission:\n  controllers: [ha, magic]\n",
    "controllers_empty": "mission:\n  controllers: []\n",
    "too_many_stations": "stations:\n" + "".join(f"  - {{name: s{i}, latitude_deg: 0, longitude_deg: 0}}\n" for i in range(1001)),
    "tle_truncated": "orbit:\n  tle_line1: '1 41731U 16051A'\n  tle_line2: '2 41731 097.3684'\n",
    "tle_and_elements": "orbit:\n  altitude_km: 500\n  tle_line1: x\n",
    "elements_inside_earth": "orbit:\n  altitude_km: 500\n  inclination_deg: 97\n  eccentricity: 0.5\n  epoch_utc: 2020-01-01T00:00:00Z\n",
    "start_outside_ephemeris": "orbit:\n  start_utc: 2099-01-01T00:00:00Z\n",
    "bad_date": "orbit:\n  start_utc: yesterday\n",
    "years_of_mission": "mission:\n  orbits: 90000\n",
    "sweep_unknown_path": "sweep:\n  grid:\n    - {path: power.capacity_W, values: [1]}\n",
    "sweep_forbidden": "sweep:\n  grid:\n    - {path: seed, values: [1, 2]}\n",
    "sweep_mixed": "sweep:\n  grid:\n    - {path: power.capacity_Wh, values: [1, abc]}\n",
    "window_shorter_than_step": "schedule:\n  max_window_s: 5\nmission:\n  controllers: [sac]\n",
    "floor_above_one": "power:\n  min_soc: 1.0\n",
    "huge_file": "description: '" + "x" * 1_100_000 + "'\n",
}

FLAG_CASES = [
    ["run", "{smoke}", "--orbits", "inf"],
    ["run", "{smoke}", "--orbits", "nan"],
    ["run", "{smoke}", "--orbits", "-1"],
    ["run", "{smoke}", "--orbits", "1e9"],
    ["run", "{smoke}", "--orbits", "abc"],
    ["run", "{smoke}", "--seed", "-5"],
    ["run", "{smoke}", "--seed", "1.5"],
    ["run", "{smoke}", "--seeds", "0"],
    ["run", "{smoke}", "--seeds", "-3"],
    ["run", "{smoke}", "--chunk-orbits", "1e-9"],
    ["run", "{smoke}", "--chunk-orbits", "0"],
    ["run", "{smoke}", "--workers", "-1"],
    ["run", "{smoke}", "--workers", "100000"],
    ["run", "{smoke}", "--controllers", ","],
    ["run", "{smoke}", "--controllers", ""],
    ["run", "{smoke}", "--controllers", "magic"],
    ["run", "{smoke}", "--controllers", "ha,,sac"],
    ["run", "{smoke}", "--bogus"],
    ["run"],
    ["run", "{missing}"],
    ["run", "{smoke}", "--set", "nope"],
    ["run", "{smoke}", "--set", "power.capacity_W=1"],
    ["run", "{smoke}", "--set", "power.capacity_Wh=-1"],
    ["run", "{smoke}", "--set", "stations[9].name=x"],
    ["run", "{smoke}", "--set", "a..b=1"],
    ["run", "{smoke}", "--out", "{file}"],
    ["run", "{smoke}", "--resume", "{out}/none"],
    ["run", "--resume", "{notasweep}"],
    ["run", "{smoke}", "--scheduler", "tcp://127.0.0.1:1", "--seeds", "2", "--out", "{out}/x"],
    ["benchmark", "{smoke}", "--trials", "0"],
    ["benchmark", "{smoke}", "--trials", "-5"],
    ["benchmark", "{smoke}", "--trials", "1e12"],
    ["benchmark", "{smoke}", "--seed", "-1"],
    ["benchmark", "{smoke}", "--workers", "-2"],
    ["benchmark", "{smoke}", "--controllers", "x"],
    ["benchmark", "{smoke}", "--controllers", ","],
    ["benchmark", "{smoke}", "--out", "{file}"],
    ["source", "{smoke}", "--step-K", "0"],
    ["source", "{smoke}", "--step-K", "-1"],
    ["source", "{smoke}", "--step-K", "nan"],
    ["source", "{missing}"],
    ["source", "{smoke}", "--out", "{file}"],
    ["train", "{smoke}", "--steps", "0"],
    ["train", "{smoke}", "--steps", "-1"],
    ["train", "{smoke}", "--set", "gamma=2"],
    ["train", "{smoke}", "--resume", "{out}/none"],
    ["train", "{smoke}", "--resume", "{crafted}"],
    ["validate", "{missing}"],
    ["validate", "{smoke}", "--set", "mission.orbits=inf"],
    ["validate"],
    ["compare", "{out}/a", "{out}/b"],
    ["compare", "{file}", "{file}"],
    ["runs", "{out}/nothing-here"],
    ["frobnicate"],
    ["run", "{smoke}", "--controllers", "sac", "--set", "controllers.sac.model_path={out}/none.safetensors"],
    ["run", "{binaryfile}"],
    ["run", "{dir}"],
]


@pytest.fixture()
def sandbox(tmp_path, monkeypatch):
    """A working folder of its own: anything written outside --out would show up here."""
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    paths = {
        "smoke": str(SMOKE),
        "missing": str(tmp_path / "missing.yaml"),
        "out": str(tmp_path / "out"),
        "file": str(tmp_path / "a_file.txt"),
        "dir": str(tmp_path),
        "binaryfile": str(tmp_path / "bin.yaml"),
        "notasweep": str(tmp_path / "notasweep"),
        "crafted": str(tmp_path / "crafted"),
    }
    Path(paths["file"]).write_text("not a folder")
    Path(paths["binaryfile"]).write_bytes(b"\x89PNG\r\n\x1a\n\x00\x00")
    Path(paths["notasweep"]).mkdir()
    (Path(paths["notasweep"]) / "x.txt").write_text("x")
    crafted = Path(paths["crafted"])
    crafted.mkdir()
    (crafted / "checkpoint.json").write_text(json.dumps({"hyper": {}}))
    return work, paths


def _check(argv: list[str], capsys, work: Path) -> None:
    before = set(work.rglob("*"))
    t0 = time.perf_counter()
    rc = main(argv)
    elapsed = time.perf_counter() - t0
    err = capsys.readouterr().err.strip()
    lines = err.splitlines()
    assert rc == 2, (argv, err)
    assert len(lines) == 1 and len(lines[0]) < 300, (argv, err[:600])
    assert "Traceback" not in err
    assert elapsed < 10.0, (argv, elapsed)
    assert set(work.rglob("*")) == before, f"{argv} wrote into the working folder"


def _run_main(argv: list[str], capsys, work: Path) -> None:
    try:
        _check(argv, capsys, work)
    except SystemExit as exc:  # argparse's own exits are our one-line Parser.error
        err = capsys.readouterr().err.strip()
        assert exc.code == 2 and len(err.splitlines()) == 1 and len(err) < 300, (argv, err)


@pytest.mark.parametrize("path, value", FIELD_CASES, ids=[f"{p}={v!r}"[:60] for p, v in FIELD_CASES])
def test_a_bad_field_value_is_one_line(path, value, sandbox, capsys, tmp_path):
    work, paths = sandbox
    data = yaml.safe_load(SMOKE.read_text())
    node = data
    for name in path.split(".")[:-1]:
        node = node.setdefault(name, {}) if isinstance(node.get(name, {}), dict) else {}
    node[path.split(".")[-1]] = value
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(data).replace("'.inf'", ".inf"))
    _run_main(["validate", str(bad), "--quiet"], capsys, work)


@pytest.mark.parametrize("name", list(RAW_YAML))
def test_a_malformed_scenario_file_is_one_line(name, sandbox, capsys, tmp_path):
    work, paths = sandbox
    bad = tmp_path / f"{name}.yaml"
    bad.write_text(SMOKE.read_text() + "\n" + RAW_YAML[name] if name in ("controllers_unknown", "controllers_empty") else RAW_YAML[name], encoding="utf-8")
    _run_main(["run", str(bad), "--quiet", "--out", paths["out"] + "/" + name], capsys, work)


@pytest.mark.parametrize("argv", FLAG_CASES, ids=[" ".join(a)[:60] for a in FLAG_CASES])
def test_a_bad_flag_or_folder_is_one_line(argv, sandbox, capsys):
    work, paths = sandbox
    args = [a.format(**paths) for a in argv]
    if args[0] in ("run", "benchmark", "source") and "--out" not in args and "--resume" not in args and len(args) > 1:
        args += ["--out", paths["out"] + "/default"]
    _run_main([*args, "--quiet"] if args[0] in ("run", "benchmark", "train") else args, capsys, work)


def test_the_corpus_is_large():
    assert len(FIELD_CASES) + len(RAW_YAML) + len(FLAG_CASES) >= 300


@pytest.mark.parametrize("field", [f for f in dataclasses.fields(Scenario) if f.name not in ("name", "description", "seed")])
def test_every_section_rejects_a_scalar_in_place_of_a_mapping(field, sandbox, capsys, tmp_path):
    work, paths = sandbox
    bad = tmp_path / "s.yaml"
    bad.write_text(f"{field.name}: 42\n")
    _run_main(["validate", str(bad)], capsys, work)
