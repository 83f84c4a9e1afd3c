"""``python -m tlsim.envs.fit_noise``: fit the ``noisy`` perception's parameters from closed-loop runs.

It runs seeded cross4 episodes with the stop_line agent on a recognizer, records the selector's
output against the true ego-lane state every frame within range, and fits per distance bin the
confusion matrix, the stickiness (how often an output repeats under unchanged truth) and the
latency (median lag from a true state change to the output's change, over changes the output was
tracking beforehand).
"""

from __future__ import annotations

import argparse
import datetime
import sys

import numpy as np

from tlsim.errors import TlsimError
from tlsim.fsutil import atomic_write_text
from tlsim.loop import SELECTOR_RANGE_M, EgoOverride, EpisodeSpec, Resources, build
from tlsim.loop.names import canonical_perception, uses_backend
from tlsim.recognition.noise_model import DEFAULT_PARAMS, N_STATES, NoisyOracleParams

BIN_EDGES_M = (0.0, 20.0, 50.0, 80.0, 120.0)


def fit(
    perception: str = "gt-boxes",
    backend: str = "rknn",
    seeds=(0, 1, 2, 3),
    departs=(20.0, 60.0),
    duration_s: float = 45.0,
) -> NoisyOracleParams:
    resources = Resources()
    counts = np.zeros((len(BIN_EDGES_M) - 1, N_STATES, N_STATES))
    stay = repeat = 0
    lags = []
    frames = 0
    for seed in seeds:
        for depart in departs:
            spec = EpisodeSpec(
                scene="cross4",
                agent="stop_line",
                perception=perception,
                backend=backend,
                seed=seed,
                duration_s=duration_s,
                ego=EgoOverride(depart_s=depart),
            )
            recs = [
                r
                for r in build(spec, resources=resources).run().records
                if r.true_state is not None and r.stop_distance_m is not None and r.stop_distance_m <= SELECTOR_RANGE_M
            ]
            frames += len(recs)
            change_t = None
            for prev, r in zip([None] + recs[:-1], recs):
                k = int(
                    np.clip(np.searchsorted(BIN_EDGES_M, r.stop_distance_m, side="right") - 1, 0, len(BIN_EDGES_M) - 2)
                )
                counts[k, int(r.true_state), int(r.selected.state)] += 1
                if prev is None:
                    continue
                if prev.true_state == r.true_state:
                    stay += 1
                    repeat += prev.selected.state == r.selected.state
                elif prev.selected.state == prev.true_state:
                    # Only changes the selector was tracking measure latency (not range or dropouts).
                    change_t = r.t_s
                else:
                    change_t = None
                if change_t is not None and r.selected.state == r.true_state and prev.selected.state != r.true_state:
                    lags.append(r.t_s - change_t)
                    change_t = None
    conf = counts.copy()
    for k in range(conf.shape[0]):
        for i in range(N_STATES):
            if conf[k, i].sum() == 0:
                conf[k, i, i] = 1.0  # never observed: assume correct (documented in provenance)
            conf[k, i] /= conf[k, i].sum()
    # Repeats under unchanged truth come both from stickiness and from the marginal chance of
    # drawing the same output; take the part above chance, clipped to [0, 0.98].
    repeat_rate = repeat / max(stay, 1)
    p_same = float(np.mean([np.sum(conf[k, i] ** 2) for k in range(conf.shape[0]) for i in range(N_STATES)]))
    rho = float(np.clip((repeat_rate - p_same) / max(1 - p_same, 1e-6), 0.0, 0.98))
    latency = float(np.median(lags)) if lags else 0.0
    provenance = {
        "command": f"python -m tlsim.envs.fit_noise --perception {perception} --backend {backend}",
        "perception": perception,
        "backend": backend if uses_backend(perception) else None,
        "scene": "cross4",
        "seeds": list(seeds),
        "departs_s": list(departs),
        "duration_s": duration_s,
        "frames": int(frames),
        "date": datetime.date.today().isoformat(),
        "counts": counts.astype(int).tolist(),
        "note": "rows never observed default to the identity",
    }
    return NoisyOracleParams(BIN_EDGES_M, conf, rho, latency, provenance)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m tlsim.envs.fit_noise", description=__doc__)
    parser.add_argument("--perception", default="gt-boxes", help="a camera perception (gt-boxes, vitlr1/3/5)")
    parser.add_argument("--backend", default="rknn")
    parser.add_argument("--out", default=str(DEFAULT_PARAMS))
    args = parser.parse_args(argv)
    try:
        params = fit(canonical_perception(args.perception, "cli", "--perception"), args.backend)
    except TlsimError as err:
        print(f"error: {err}", file=sys.stderr)
        return 2
    atomic_write_text(args.out, params.to_json() + "\n")
    print(
        f"wrote {args.out}: {params.provenance['frames']} frames, rho={params.rho:.3f}, latency={params.latency_s:.3f} s"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
