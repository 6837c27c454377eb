"""``benchmarks.excitation_cost``'s whole-process split: every attempt of ``run.run_case`` (a failed shadow window
redoes the run) timed around ``run._run_case`` and split by the run.json it wrote; an attempt whose probes failed
wrote none and is all preparation, not the previous attempt's figures."""

import importlib
import json
import os
import time

import pytest

from benchmarks.excitation_cost import split_text, whole_process


def test_each_attempt_is_split_by_its_own_run_json(tmp_path, monkeypatch):
    rm = importlib.import_module("mjdrive.transient.run")
    calls = []

    def fake(*, out_dir, written):
        t0 = time.process_time()
        while time.process_time() - t0 < 0.02:  # some CPU inside the attempt
            pass
        if written:
            rec = {"preparation_cpu_s": 0.001, "cpu_s": 0.002, "step_choice": {"scheme": "rk4", "time_step_s": 1e-5},
                   "verification": {"cpu_s": 0.003, "max_error": 0.004}}
            (out_dir / "run.json").write_text(json.dumps(rec))
        calls.append(written)
        return "done"

    monkeypatch.setattr(rm, "_run_case", fake)
    (tmp_path / "run.json").write_text("{}")
    os.utime(tmp_path / "run.json", (0, 0))  # a stale file of an earlier run

    def two_attempts():
        rm._run_case(out_dir=tmp_path, written=False)  # its probes failed: no file of its own
        return rm._run_case(out_dir=tmp_path, written=True)

    result, whole, attempts = whole_process(two_attempts)
    assert result == "done" and calls == [False, True] and len(attempts) == 2
    first, second = attempts
    assert first["scheme"] == "?" and first["preparation"] == first["whole"] and first["loop"] == 0.0
    assert (second["scheme"], second["preparation"], second["loop"], second["windows"]) == ("rk4", 0.001, 0.002, 0.003)
    assert second["rest"] == pytest.approx(second["whole"] - 0.006)
    assert whole >= first["whole"] + second["whole"] and rm._run_case is fake  # restored
    text = split_text("excited", whole, attempts)
    assert "2 attempt(s)" in text and "rk4 at 1e-05 s" in text and "(largest 0.004)" in text
