"""Does every shipped policy reproduce from the command its JSON records? (issue 22)

    python benchmarks/policy_reproduce.py [--policies sac_leo,sac_mission_leo] [--steps N]

For each ``mission/models/<name>.safetensors``, read the ``command`` in its ``.json`` and run
it as written from the repository root (``python`` / ``mission`` are this interpreter; only
the output locations ``--out`` and ``--export`` are moved to a temporary folder, which the
weights do not depend on), then compare the exported weights' SHA-256 with the shipped
``weights_sha256``. The scenario's resolved text is compared too, where the JSON records its
SHA-256 (``scenario_sha256``): a changed scenario explains a changed policy.

``--steps N`` is the quick check: the recorded command with ``--steps N`` (N one of the
trainer's fingerprint steps, 1000, 3000 or 10000). Its weights are compared with the shipped
run's own weights at step N (``weights_sha256_at_step`` in the JSON, recorded by the long
run as it passed step N). A policy whose JSON has no fingerprints (trained before they were
recorded) gets a determinism check only: the short command twice, the two SHA-256 compared.

Prints one row per policy and exits 1 if any differs.
"""

from __future__ import annotations

import argparse
import json
import shlex
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODELS = ROOT / "mission" / "models"
FINGERPRINT_STEPS = (1000, 3000, 10000)  # mission.rl.callbacks.FINGERPRINT_STEPS (not imported: no RL stack needed)


def command_argv(command: str) -> list[str]:
    """The recorded command as an argument list for this interpreter (``python`` and ``mission`` replaced)."""
    words = shlex.split(command)
    if words[:1] == ["mission"]:
        return [sys.executable, "-m", "mission", *words[1:]]
    if words[:1] in (["python"], ["python3"]):
        return [sys.executable, *words[1:]]
    raise SystemExit(f"error: recorded command {command!r} is not a mission or python command")


def parses(argv: list[str]) -> str:
    """``yes`` if the command's arguments parse as ``mission train``'s (without running it), else the error."""
    cmd = argv[2:] if argv[1:2] == ["-m"] else argv[1:]
    if cmd[:2] == ["mission", "train"]:
        args = cmd[2:]
    elif cmd[:1] == ["mission.train"]:
        args = cmd[1:]
    elif cmd[:1] == ["mission.rl.train_mission"]:
        from mission.rl.train_mission import as_train_argv

        args = as_train_argv(cmd[1:])
    else:
        return f"no: {' '.join(cmd[:2])} is not a training command"
    from mission.cli.train import _parser

    try:
        _parser().parse_args(args)
    except SystemExit:
        return "no"
    return "yes"


def with_option(argv: list[str], flag: str, value: str) -> list[str]:
    """``argv`` with ``flag VALUE`` replaced (or added)."""
    out = list(argv)
    for i, a in enumerate(out):
        if a == flag and i + 1 < len(out):
            out[i + 1] = value
            return out
        if a.startswith(flag + "="):
            out[i] = f"{flag}={value}"
            return out
    return [*out, flag, value]


def run(argv: list[str], work: Path, steps: int | None) -> tuple[dict, float]:
    """Run the command with its outputs in ``work`` (and ``--steps``); return the exported policy's JSON and the wall time."""
    export = work / "policy.safetensors"
    argv = with_option(with_option(argv, "--out", str(work / "run")), "--export", str(export))
    if steps is not None:
        argv = with_option(argv, "--steps", str(steps))
    if "--quiet" not in argv:
        argv = [*argv, "--quiet"]
    t0 = time.perf_counter()
    proc = subprocess.run(argv, cwd=ROOT, capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if proc.returncode != 0:
        raise RuntimeError(f"exit {proc.returncode}: {proc.stderr.strip().splitlines()[-1:]}")
    return json.loads(Path(str(export) + ".json").read_text()), wall


def check(name: str, steps: int | None) -> dict:
    meta = json.loads((MODELS / f"{name}.safetensors.json").read_text())
    argv = command_argv(meta["command"])
    row = {"policy": name, "command": meta["command"], "parses": parses(argv), "steps": steps or "as recorded"}
    if row["parses"] != "yes":
        return {**row, "result": "DOES NOT PARSE"}
    with tempfile.TemporaryDirectory(prefix="reproduce-") as tmp:
        fresh, wall = run(argv, Path(tmp) / "a", steps)
        row["wall_s"] = round(wall, 1)
        if "scenario_sha256" in meta and steps is None:  # (--steps changes the scenario's total_steps)
            row["scenario"] = "same" if fresh.get("scenario_sha256") == meta["scenario_sha256"] else "CHANGED"
        if steps is None:
            row["expected"], row["got"] = meta["weights_sha256"], fresh["weights_sha256"]
            row["result"] = "REPRODUCED" if row["got"] == row["expected"] else "DIFFERS"
        elif str(steps) in meta.get("weights_sha256_at_step", {}):
            row["expected"] = meta["weights_sha256_at_step"][str(steps)]
            row["got"] = fresh["weights_sha256_at_step"][str(steps)]
            row["result"] = "PREFIX REPRODUCED" if row["got"] == row["expected"] else "PREFIX DIFFERS"
        else:
            again, wall2 = run(argv, Path(tmp) / "b", steps)
            row["wall_s"] = round(wall + wall2, 1)
            row["expected"], row["got"] = fresh["weights_sha256"], again["weights_sha256"]
            row["result"] = "DETERMINISTIC (no recorded prefix to compare)" if row["got"] == row["expected"] else "NOT DETERMINISTIC"
    if "DIFFERS" in str(row["result"]):
        row["libraries"] = library_difference(meta.get("libraries"))
    return row


def library_difference(recorded: dict | None) -> str:
    """Which numeric libraries differ from the ones the policy was trained with (the weights follow every ulp)."""
    from mission.reporting.provenance import library_versions

    if not recorded:
        return "not recorded in the policy's JSON (trained before they were): a different install may explain the difference"
    now = library_versions()
    diff = [f"{k} {recorded.get(k, '-')} -> {now.get(k, '-')}" for k in sorted(set(recorded) | set(now)) if recorded.get(k) != now.get(k)]
    return "; ".join(diff) or "the same as the training's: the code changed"


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--policies", default=",".join(sorted(p.name.removesuffix(".safetensors.json") for p in MODELS.glob("*.safetensors.json"))))
    ap.add_argument(
        "--steps", type=int, default=None, choices=FINGERPRINT_STEPS, help="quick check: this many steps against the shipped run's weights at that step"
    )
    a = ap.parse_args()
    bad = 0
    for name in a.policies.split(","):
        try:
            row = check(name, a.steps)
        except RuntimeError as exc:
            row = {"policy": name, "result": f"FAILED TO RUN ({exc})"}
        bad += not str(row["result"]).startswith(("REPRODUCED", "PREFIX REPRODUCED", "DETERMINISTIC"))
        print(json.dumps(row), flush=True)
    return 1 if bad else 0


if __name__ == "__main__":
    raise SystemExit(main())
