"""Write a deployment bundle: everything a runtime outside Python needs to decide as the
streaming classifier does (skcontact.deployment.export_bundle, docs/bundle-schema.md).

--model is a fitted contact classifier (a .skc file of skcontact.save: any recommended
configuration, a ChannelScaler pipeline, a RecallGuarantee of skcontact guarantee --out);
--out the bundle's folder (new, empty, or a previous bundle's). The bundle holds
manifest.json (channels, sampling, onset rule, decision schedule, vote with a recall
guarantee's threshold, bad-sample policy, the model graph), weights.bin, model.onnx,
model.pt for graph nodes a native runtime cannot compute (networks, the ROCKET features),
and golden/: freshly simulated recordings (MuJoCo) and a copy with bad samples, with the
decisions the Python stream makes on them. --no-golden leaves the golden vectors out.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from ..choices import ON_BAD_SAMPLE

    parser.add_argument("--model", type=Path, default=None,
                        help="fitted contact classifier (.skc of skcontact.save; required)")
    parser.add_argument("--out", type=Path, default=None,
                        help="the bundle's folder (required)")
    parser.add_argument("--no-golden", action="store_true",
                        help="write no golden streams and decisions")
    parser.add_argument("--on-bad-sample", choices=ON_BAD_SAMPLE, default="hold",
                        help="the bundle's bad-sample policy (default hold)")
    parser.add_argument("--seed", type=int, default=None,
                        help="seed of the simulated golden recordings (default "
                             "skcontact.deployment.GOLDEN_SEED)")


def run(args) -> int:
    from ..deployment import export_bundle, iter_nodes, load

    if args.model is None or args.out is None:
        raise ValueError("--model FILE and --out DIR are required")
    if not args.model.is_file():
        raise ValueError(f"--model {args.model}: no such file")
    model = load(args.model)
    seed = {} if args.seed is None else {"random_state": args.seed}
    try:
        folder = export_bundle(model, args.out, golden=[] if args.no_golden else None,
                               on_bad_sample=args.on_bad_sample, **seed)
    except TypeError as error:  # a model without a window module
        raise ValueError(str(error)) from None
    manifest = json.loads((folder / "manifest.json").read_text())
    cascade = manifest["cascade"] if manifest["decision"] == "cascade" else None
    models = [e["model"] for e in cascade["exits"]] if cascade else [manifest["model"]]
    ops = sorted({node["op"] for model in models for node in iter_nodes(model["graph"])})
    realtime_safe = all(model["realtime_safe"] for model in models)
    files = ", ".join(model["onnx"] for model in models)
    print(f"bundle of {manifest['owner']} written to {folder}: manifest.json, weights.bin, "
          f"{files}{', TorchScript files' if not realtime_safe else ''}")
    print(f"model graph: {', '.join(ops)} (realtime_safe: {realtime_safe}); classes "
          f"{manifest['classes']}")
    guarantee = manifest["guarantee"]
    if guarantee is not None:
        print(f"recall guarantee: {guarantee['target_class']} recall {guarantee['recall']} at "
              f"confidence {guarantee['confidence']}, threshold {guarantee['threshold']:.6g} "
              "(the vote's priority rule)")
    if cascade is not None:
        guard = ("" if cascade["guard_threshold"] is None else
                 f"; guard: {cascade['target_class']} recall {cascade['recall']}, threshold "
                 f"{cascade['guard_threshold']:g}")
        print(f"exit cascade: exits at {', '.join(f'{ms:g}' for ms in cascade['exit_ms'])} "
              f"ms, stopping threshold {cascade['threshold']} (excess error at most "
              f"{cascade['max_excess_error']:g} at confidence {cascade['confidence']:g}, "
              f"{cascade['n_calibration_recordings']} calibration recordings){guard}")
    streams = {entry["stream"] for entry in manifest["golden"]}
    print(f"golden: {len(streams)} streams, {len(manifest['golden'])} decision files (the "
          "Python stream's, one per stream and bad-sample policy)")
    return 0
