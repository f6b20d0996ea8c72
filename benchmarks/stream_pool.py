"""Pool several ``jsl evaluate-stream --json`` results into one continuous-recognition benchmark.

Usage::

    python benchmarks/stream_pool.py A.json B.json ... [--json POOLED.json]

Each input is the output of ``jsl evaluate-stream MODEL DATASET --json A.json`` on one
sentence dataset; all must come from the same model and spotter settings (else an
error), each dataset once. The sentences are scored as one set
(:func:`jsl.recognizer.stream_eval.pool_results`): counts summed, latencies in one
distribution. Printed: the per-distance table of ``jsl evaluate-stream``, then the
latency of the signs followed by a direct transition and the sets pooled.
"""

from __future__ import annotations

import argparse
import json
import sys

from jsl.core.dataset import write_json_atomic
from jsl.recognizer.stream_eval import StreamEvaluationError, format_stream_table, pool_results


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n", 1)[0])
    ap.add_argument("results", nargs="+", help="evaluate-stream JSON files")
    ap.add_argument("--json", help="write the pooled result here")
    args = ap.parse_args(argv)
    loaded = []
    try:
        for path in args.results:
            try:
                with open(path, encoding="utf-8") as f:
                    loaded.append(json.load(f))
            except (OSError, json.JSONDecodeError) as exc:
                raise StreamEvaluationError(f"{path}: cannot read it as JSON ({exc})") from None
        pooled = pool_results(loaded, names=args.results)
    except StreamEvaluationError as exc:
        print(f"stream_pool: error: {exc}", file=sys.stderr)
        return 2
    print(format_stream_table(pooled))
    a = pooled["all"]
    if a["direct_signs"]:
        print(f"\nsigns followed by a direct transition: {a['direct_signs']}, latency median "
              f"{a['direct_latency_ms_median']:.0f} ms, p95 {a['direct_latency_ms_p95']:.0f} ms")
    for s in pooled["sets"]:
        print(f"{s['name']}: {s['sentences']} sentences, subjects {', '.join(s['subjects'])}")
    if args.json:
        write_json_atomic(args.json, pooled)
        print(f"wrote {args.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
