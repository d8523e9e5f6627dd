#!/usr/bin/env python3
"""Run a `vbs sweep` on a Dask cluster: one `vbs sweep SPEC --shard K/N` task per shard.

    scripts/sweep_dask.py SPEC.toml --out results.csv|results.parquet
                          (--scheduler ADDRESS | --local WORKERS) [--shards N]
                          [--vbs PATH] [--jobs J]

Each task runs the `vbs` binary on a worker (found by --vbs, else `vbs` on the worker's PATH,
else target/release/vbs of this repository) and returns its shard's rows; the rows are
written in case order as each shard's turn comes (the same rows, with the same indices, as
one `vbs sweep` would write): CSV, or Parquet (pyarrow) when the name ends in .parquet. The
workers must see the spec, and the files it names, at the same path (a shared file system,
or the same checkout on every machine). `--local W` starts a LocalCluster of W worker
processes on this machine, so a laptop runs the same command a cluster does.

Exit codes: 0 the sweep ran (rows that could not run say so in their status), 2 bad usage or
a bad spec (vbs's message), 1 a task that failed otherwise.
"""
import argparse
import csv
import io
import os
import shutil
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def find_vbs(given):
    """The vbs binary: --vbs, else `vbs` on PATH, else this repository's target/release/vbs."""
    if given:
        return given
    on_path = shutil.which("vbs")
    if on_path:
        return on_path
    return os.path.join(REPO, "target", "release", "vbs")


def run_shard(vbs, spec, k, n, jobs):
    """On a worker: `vbs sweep SPEC --shard K/N`; returns (exit code, stderr, CSV text)."""
    exe = vbs if os.path.exists(vbs) else shutil.which(os.path.basename(vbs)) or vbs
    with tempfile.TemporaryDirectory(prefix="vbs-sweep-") as d:
        out = os.path.join(d, f"shard-{k}-of-{n}.csv")
        cmd = [exe, "sweep", spec, "--out", out, "--shard", f"{k}/{n}", "--quiet"]
        if jobs:
            cmd += ["--jobs", str(jobs)]
        try:
            r = subprocess.run(cmd, capture_output=True, text=True)
        except OSError as e:
            return 1, f"cannot run {exe}: {e}", ""
        text = ""
        if r.returncode == 0:
            with open(out, encoding="utf-8") as f:
                text = f.read()
        return r.returncode, r.stderr.strip(), text


class CsvSink:
    """Rows to CSV: the first shard's header, then every shard's rows."""

    def __init__(self, path):
        self.f = open(path, "w", encoding="utf-8", newline="")
        self.header = None

    def write(self, text):
        head, _, rows = text.partition("\n")
        if self.header is None:
            self.header = head
            self.f.write(head + "\n")
        elif head != self.header:
            raise RuntimeError(f"a shard's header differs: {head!r} vs {self.header!r}")
        self.f.write(rows)

    def close(self):
        self.f.close()


class ParquetSink:
    """Rows to Parquet, one row group per shard, typed from the header: `case` an integer,
    `events` and `status` text, the outputs numbers; a swept key a number unless the first
    shard holding rows shows text in it (e.g. actuator.topology)."""

    def __init__(self, path):
        import pyarrow  # noqa: F401  (fail early, before the sweep, if it is missing)

        self.path = path
        self.writer = None
        self.header = None
        self.types = None

    def _types(self, header, rows):
        import pyarrow as pa

        types = {}
        for j, name in enumerate(header):
            if name == "case":
                types[name] = pa.int64()
            elif name in ("events", "status"):
                types[name] = pa.string()
            else:
                numeric = True
                for r in rows:
                    v = r[j] if j < len(r) else ""
                    if v == "":
                        continue
                    try:
                        float(v)
                    except ValueError:
                        numeric = False
                        break
                types[name] = pa.float64() if numeric else pa.string()
        return types

    def write(self, text):
        import pyarrow as pa
        import pyarrow.csv as pv
        import pyarrow.parquet as pq

        head = next(csv.reader([text.partition("\n")[0]]))
        if self.header is None:
            self.header = head
        elif head != self.header:
            raise RuntimeError(f"a shard's header differs: {head} vs {self.header}")
        rows = list(csv.reader(io.StringIO(text)))[1:]
        if not rows:
            return
        if self.types is None:
            self.types = self._types(head, rows)
        table = pv.read_csv(
            io.BytesIO(text.encode("utf-8")),
            convert_options=pv.ConvertOptions(
                column_types=self.types, strings_can_be_null=False, quoted_strings_can_be_null=False
            ),
        )
        schema = pa.schema([(n, self.types[n]) for n in head])
        table = table.select(head).cast(schema)
        if self.writer is None:
            self.writer = pq.ParquetWriter(self.path, schema)
        self.writer.write_table(table)

    def close(self):
        import pyarrow as pa
        import pyarrow.parquet as pq

        if self.writer is None:
            # No rows at all: an empty table with the header's columns.
            names = self.header or ["case", "status"]
            schema = pa.schema([(n, pa.int64() if n == "case" else pa.string()) for n in names])
            pq.write_table(schema.empty_table(), self.path)
        else:
            self.writer.close()


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("spec", help="the sweep spec (TOML), as for vbs sweep")
    ap.add_argument("--out", required=True, help="results.csv or results.parquet")
    where = ap.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", help="address of a running Dask scheduler (tcp://host:8786)")
    where.add_argument("--local", type=int, metavar="WORKERS", help="start a LocalCluster of this many workers")
    ap.add_argument("--shards", type=int, help="number of tasks (default: 4 per worker)")
    ap.add_argument("--vbs", help="the vbs binary on the workers (default: vbs on PATH, else target/release/vbs)")
    ap.add_argument("--jobs", type=int, help="threads per task (default: with --local, the cores per worker; else all of the worker's)")
    a = ap.parse_args()

    def usage(msg):
        print(f"sweep_dask.py: {msg}", file=sys.stderr)
        return 2

    ext = os.path.splitext(a.out)[1].lower()
    if ext not in (".csv", ".parquet"):
        return usage(f"--out {a.out}: unknown output type (allowed: a .csv or .parquet file)")
    if a.local is not None and a.local < 1:
        return usage(f"--local {a.local}: at least one worker is needed")
    if a.shards is not None and a.shards < 1:
        return usage(f"--shards {a.shards}: at least one shard is needed")
    if a.jobs is not None and a.jobs < 1:
        return usage(f"--jobs {a.jobs}: at least one thread is needed")
    spec = os.path.abspath(a.spec)
    if not os.path.isfile(spec):
        return usage(f"{a.spec}: no such spec file")
    try:
        sink = ParquetSink(a.out) if ext == ".parquet" else CsvSink(a.out)
    except ImportError as e:
        return usage(f"--out {a.out}: Parquet needs pyarrow ({e})")
    except OSError as e:
        return usage(f"--out {a.out}: cannot write it: {e}")

    from dask.distributed import Client, LocalCluster, as_completed

    vbs = find_vbs(a.vbs)
    cluster = None
    if a.local is not None:
        cluster = LocalCluster(n_workers=a.local, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
        jobs = a.jobs or max(1, (os.cpu_count() or 1) // a.local)
    else:
        client = Client(a.scheduler)
        jobs = a.jobs
    try:
        workers = max(1, len(client.scheduler_info().get("workers", {})))
        n = a.shards or 4 * workers
        futures = {
            client.submit(run_shard, vbs, spec, k, n, jobs, key=f"vbs-sweep-{k}-of-{n}", pure=False): k
            for k in range(1, n + 1)
        }
        done, next_k, code = {}, 1, 0
        for fut in as_completed(futures):
            k = futures[fut]
            rc, err, text = fut.result()
            if rc != 0:
                print(f"sweep_dask.py: shard {k}/{n}: vbs sweep exited {rc}: {err}", file=sys.stderr)
                code = 2 if rc == 2 else 1
                break
            done[k] = text
            while next_k in done:
                sink.write(done.pop(next_k))
                next_k += 1
            print(f"sweep_dask.py: shard {k}/{n} done", file=sys.stderr)
        sink.close()
        if code:
            for f in futures:
                f.cancel()
            os.remove(a.out)
            return code
        print(f"sweep_dask.py: {n} shards -> {a.out}", file=sys.stderr)
        return 0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


if __name__ == "__main__":
    sys.exit(main())
