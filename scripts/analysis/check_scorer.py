#!/usr/bin/env python3
"""Writes tests/data/mir_eval_cases.json: synthetic reference/estimate pairs (fixed seed)
with mir_eval 0.8.2's onset F, beat F and continuity (CMLc, CMLt, AMLc, AMLt). tests/integration/audio/scorer.rs
checks raybeat's scorer against these numbers.

    python3 scripts/analysis/check_scorer.py
"""
import json, pathlib
import numpy as np
import mir_eval

rng = np.random.default_rng(20261213)
cases = []
for i in range(12):
    period = rng.uniform(0.3, 1.0)
    ref = np.arange(0.0, 40.0, period) + rng.uniform(0, 0.2)
    kind = i % 4
    if kind == 0:   # jittered, some dropped, some extra
        est = ref + rng.normal(0, 0.03, len(ref))
        est = est[rng.random(len(est)) > 0.1]
        est = np.sort(np.concatenate([est, rng.uniform(0, 40, 5)]))
    elif kind == 1:  # off-beat
        est = ref + period / 2
    elif kind == 2:  # double tempo
        est = np.sort(np.concatenate([ref, ref + period / 2]))
    else:            # drifting tempo
        est = ref * 1.02 + rng.normal(0, 0.01, len(ref))
    est = est[(est >= 0)]
    ref_t, est_t = mir_eval.beat.trim_beats(ref), mir_eval.beat.trim_beats(est)
    cmlc, cmlt, amlc, amlt = mir_eval.beat.continuity(ref_t, est_t)
    cases.append({
        "reference": ref.tolist(), "estimate": est.tolist(),
        "onset_f": mir_eval.onset.f_measure(ref, est, window=0.05)[0],
        "beat_f": mir_eval.beat.f_measure(ref_t, est_t),
        "cml_c": cmlc, "cml_t": cmlt, "aml_c": amlc, "aml_t": amlt,
    })
out = pathlib.Path(__file__).resolve().parents[2] / "tests/data/mir_eval_cases.json"
out.write_text(json.dumps({"mir_eval": mir_eval.__version__, "cases": cases}, indent=0))
print(f"wrote {len(cases)} cases to {out}")
