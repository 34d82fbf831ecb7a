"""diskify-batch on a Dask cluster: every mesh is a task on dask.distributed workers.

    python3 -m diskify.batch INPUTS... -o OUTDIR [--scheduler ADDRESS|local] [--workers N]
                             [--isolate] [--tool segment|cut] [--timeout SEC] [--memory MB]
                             [--shard I/N] [--force] [--gallery] [--tool-args=ARG ...] [-q]

The same inputs (files, folders, manifests), outputs (OUTDIR/<name>.obj, .json, .log and the
tool's other files) and ledger (OUTDIR/batch.jsonl, one row per finished mesh: input, name,
status ok|failed|timeout|crashed, exit_code, seconds, detail, recovered) as diskify-batch, and
the same resume rule: a mesh whose report parses and whose listed outputs exist is done and
skipped (and gets a row from its report if a killed batch left it without one).

Each task runs the mesh through the module in the worker process (the default), or through the
diskify-segment / diskify-cut executable in a child process (--isolate: a crash, a hang or an
exhausted memory limit then kills the child only). A worker that dies (killed, crashed, out of
its memory limit) loses no mesh: Dask runs its tasks again on another worker; a mesh that kills
four workers is recorded as crashed. Time limit: --isolate kills the child after --timeout
seconds; the module stops the mesh at its next pipeline stage. Memory limit: --isolate limits
the child's address space to --memory MiB; with --scheduler local the module's workers get a
--memory MiB limit each (Dask's nanny restarts a worker over it).

The driver writes batch.jsonl; the workers write the meshes' files, so with a remote scheduler
every worker must see INPUTS and OUTDIR at the same paths. A progress bar goes to stderr.
Exit status: 0 if every mesh succeeded, 3 if some failed, 1 for an error of the batch itself.
"""

import argparse
import json
import os
import re
import signal
import subprocess
import sys
import threading
import time

from . import _diskify

TOOL_NAMES = {"segment": "diskify-segment", "cut": "diskify-cut"}


# --- what diskify-batch does, in Python -----------------------------------------------------

def output_names(files):
    """The output base name of each input: its stem, "-2", "-3", ... for repeated stems."""
    seen, names = {}, []
    for f in files:
        stem = os.path.splitext(os.path.basename(f))[0]
        seen[stem] = seen.get(stem, 0) + 1
        names.append(stem if seen[stem] == 1 else f"{stem}-{seen[stem]}")
    return names


def dump_row(row):
    """A ledger row as diskify-batch writes it (nlohmann's compact dump: sorted keys)."""
    return json.dumps(row, sort_keys=True, separators=(",", ":"), ensure_ascii=False)


class Ledger:
    """OUTDIR/batch.jsonl: each row goes out in one write(2) with O_APPEND, so a batch killed at
    any instant leaves whole rows and at most a partial last line, which is ended here."""

    def __init__(self, path):
        self.last_status = {}
        if os.path.exists(path):
            with open(path, "rb") as f:
                data = f.read()
            for line in data.splitlines():
                try:
                    row = json.loads(line)
                except ValueError:
                    continue
                if isinstance(row, dict) and isinstance(row.get("name"), str) and \
                        isinstance(row.get("status"), str):
                    self.last_status[row["name"]] = row["status"]
        else:
            data = b""
        self.fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_APPEND | os.O_CLOEXEC, 0o644)
        if data and not data.endswith(b"\n"):
            self._write(b"\n")

    def _write(self, data):
        while data:
            data = data[os.write(self.fd, data):]

    def append(self, row):
        self._write((dump_row(row) + "\n").encode())
        self.last_status[row["name"]] = row["status"]

    def close(self):
        os.close(self.fd)


def finished_report(report, outdir):
    """The report of a finished mesh, or None: it parses and every output it lists exists (the
    tools write the report last)."""
    try:
        with open(report, "rb") as f:
            j = json.load(f)
    except (OSError, ValueError):
        return None
    if not isinstance(j, dict):
        return None
    outputs = j.get("outputs", {})
    if isinstance(outputs, dict):
        for value in outputs.values():
            if not isinstance(value, str) or \
                    not os.path.exists(os.path.join(outdir, os.path.basename(value))):
                return None
    return j


def recovered_row(input_path, name, report):
    seconds = sum(t for t in report.get("seconds", {}).values() if isinstance(t, (int, float)))
    return {"input": input_path, "name": name, "status": "ok", "exit_code": 0,
            "seconds": seconds, "detail": "", "recovered": True}


TEMPORARY = re.compile(r"\.tmp-[0-9]+$")


def remove_stale_temporaries(outdir, names):
    """Removes the temporaries (<file>.tmp-<pid>) that killed workers left for `names`."""
    mine = set(names)
    for entry in os.listdir(outdir):
        if not TEMPORARY.search(entry):
            continue
        base = TEMPORARY.sub("", entry)
        while "." in base:
            base = base.rsplit(".", 1)[0]
            if base in mine:
                os.remove(os.path.join(outdir, entry))
                break


def last_error_line(log):
    last = ""
    try:
        with open(log, errors="replace") as f:
            for line in f:
                if "error" in line:
                    last = line.rstrip("\n")
    except OSError:
        pass
    return last


# --- one mesh: the task ---------------------------------------------------------------------

def tool_arguments(out, gallery, gallery_size, tool_args):
    """diskify-batch's arguments for one mesh (after the executable and the input)."""
    args = ["-q", "-o", out + ".obj", "--report", out + ".json"]
    if gallery:
        args += ["--layout", out + ".layout.png", "--render", out + ".regions.png", "--checker",
                 out + ".checker.png", "--picture-size", str(gallery_size)]
        if not any(a.split("=")[0] == "--metrics" for a in tool_args):
            args.append("--metrics")
    # Many meshes run at once on the workers: one thread each, unless the tool's arguments say.
    if not any(a.split("=")[0] == "--threads" for a in tool_args):
        args += ["--threads", "1"]
    return args + list(tool_args)


def _die_with_parent():
    """In the child of --isolate: die with the worker (Linux PR_SET_PDEATHSIG = SIGKILL)."""
    try:
        import ctypes
        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGKILL)
    except (OSError, AttributeError):
        pass


def run_isolated(task):
    exe = os.path.join(task["tools_dir"] or "", TOOL_NAMES[task["tool"]])
    if not os.access(exe, os.X_OK):
        return {"status": "failed", "exit_code": 127, "detail": f"{exe}: tool not found"}
    memory = task["memory_mb"]

    def limit():
        _die_with_parent()
        if memory > 0:
            import resource
            size = int(memory * 1024 * 1024)
            resource.setrlimit(resource.RLIMIT_AS, (size, size))

    log = task["out"] + ".log"
    with open(log, "wb") as out:
        child = subprocess.Popen([exe, task["input"]] + task["args"], stdout=out, stderr=out,
                                 stdin=subprocess.DEVNULL, preexec_fn=limit)
        try:
            code = child.wait(timeout=task["timeout"])
        except subprocess.TimeoutExpired:
            child.kill()
            child.wait()
            return {"status": "timeout", "exit_code": 0,
                    "detail": f"killed after {task['timeout']:.6f} s", "pid": child.pid}
    if code < 0:
        return {"status": "crashed", "exit_code": 0,
                "detail": f"signal {signal.strsignal(-code)}", "pid": child.pid}
    if code != 0:
        return {"status": "failed", "exit_code": code, "detail": last_error_line(log),
                "pid": child.pid}
    return {"status": "ok", "exit_code": 0, "detail": "", "pid": child.pid}


def run_in_module(task):
    """The mesh through the module in this worker process, with the tool's exit status and
    error line (written to <name>.log as the tool with -q would print it)."""
    cancel = _diskify.Cancel()
    outcome = {}

    def work():
        try:
            _diskify.run(task["tool"], task["args"], path=task["input"], cancel=cancel)
            outcome.update(status="ok", exit_code=0, detail="")
        except _diskify.Cancelled:
            outcome.update(status="timeout", exit_code=0,
                           detail=f"killed after {task['timeout']:.6f} s")
        except Exception as e:  # every error of a mesh is a result of the batch
            outcome.update(status="failed", exit_code=1,
                           detail=f"{TOOL_NAMES[task['tool']]}: error: {e}")

    thread = threading.Thread(target=work, daemon=True)
    thread.start()
    thread.join(task["timeout"])
    if thread.is_alive():
        cancel.cancel()  # stops at the next stage; the mesh writes nothing more
        thread.join()
        outcome.update(status="timeout", exit_code=0,
                       detail=f"killed after {task['timeout']:.6f} s")
    with open(task["out"] + ".log", "w") as log:
        if outcome["detail"] and outcome["status"] == "failed":
            log.write(outcome["detail"] + "\n")
    return outcome


def process_mesh(task):
    """Runs one mesh (a Dask task): returns its outcome; never raises for a mesh's failure."""
    begin = time.monotonic()
    outcome = run_isolated(task) if task["isolate"] else run_in_module(task)
    outcome["seconds"] = time.monotonic() - begin
    if outcome["status"] != "ok":
        # A failed mesh must not count as done on resume.
        try:
            os.remove(task["out"] + ".json")
        except OSError:
            pass
    return outcome


# --- the batch ------------------------------------------------------------------------------

class Progress:
    """A progress bar on stderr (one line per mesh when stderr is not a terminal)."""

    def __init__(self, total, quiet):
        self.total, self.quiet, self.done, self.failed = total, quiet, 0, 0
        self.begin = time.monotonic()
        self.tty = sys.stderr.isatty()

    def update(self, name, status, detail):
        self.done += 1
        self.failed += status != "ok"
        if self.quiet:
            return
        elapsed = time.monotonic() - self.begin
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else 0.0
        if self.tty:
            width = 30
            filled = int(width * self.done / max(self.total, 1))
            sys.stderr.write(f"\r[diskify.batch] [{'#' * filled}{'.' * (width - filled)}] "
                             f"{self.done}/{self.total}, {self.failed} failed, "
                             f"{rate:.2f} meshes/s, ETA {eta:.0f} s ")
            if self.done == self.total:
                sys.stderr.write("\n")
        else:
            sys.stderr.write(f"[diskify.batch] {self.done}/{self.total} {name}: {status}"
                             f"{' - ' + detail if detail else ''} ({rate:.2f} meshes/s, "
                             f"ETA {eta:.0f} s)\n")
        sys.stderr.flush()


def parse_arguments(argv):
    p = argparse.ArgumentParser(
        prog="python3 -m diskify.batch",
        description="diskify-batch on a Dask cluster: every mesh is a task on dask.distributed "
                    "workers, through the module (default) or the tools (--isolate).")
    p.add_argument("inputs", nargs="+", metavar="INPUTS",
                   help="mesh files, folders (every .obj .off .ply .stl inside) and manifests "
                        "(.txt, .tsv or .csv with a mesh path per line)")
    p.add_argument("-o", "--output-dir", required=True, help="folder for the results (created)")
    p.add_argument("--scheduler", default="local",
                   help="a Dask scheduler's address (tcp://host:8786), or local: a LocalCluster "
                        "of --workers processes on this machine (default)")
    p.add_argument("--workers", type=int, default=os.cpu_count() or 1,
                   help="worker processes of the local cluster (default: the CPU count)")
    p.add_argument("--isolate", action="store_true",
                   help="run each mesh in a diskify-segment / diskify-cut child process")
    p.add_argument("--tool", choices=["segment", "cut"], default="segment")
    p.add_argument("--shard", default="0/1", help="I/N: only the meshes whose index in the "
                   "sorted input list is I mod N")
    p.add_argument("--timeout", type=float, default=600.0, help="seconds per mesh (600)")
    p.add_argument("--memory", type=float, default=0.0,
                   help="MiB per mesh: the child's address space (--isolate) or each local "
                        "worker's memory (0 = none)")
    p.add_argument("--force", action="store_true", help="rerun meshes that already have a report")
    p.add_argument("-q", "--quiet", action="store_true", help="no progress bar")
    p.add_argument("--gallery", action="store_true",
                   help="pictures and metrics per mesh, and OUTDIR/index.html")
    p.add_argument("--gallery-size", type=int, default=384)
    p.add_argument("--tool-args", action="append", default=[],
                   help="an extra argument for the tool, e.g. --tool-args=--param "
                        "--tool-args=mvc")
    p.add_argument("--tools-dir", default=None,
                   help="folder of diskify-segment / diskify-cut for --isolate "
                        "(default: diskify.tools_dir())")
    a = p.parse_args(argv)
    m = re.fullmatch(r"(\d+)/(\d+)", a.shard)
    if not m or int(m.group(2)) == 0 or int(m.group(1)) >= int(m.group(2)):
        p.error(f"--shard: expected I/N with 0 <= I < N, got '{a.shard}'")
    a.shard_index, a.shard_count = int(m.group(1)), int(m.group(2))
    if a.timeout <= 0:
        p.error("--timeout: must be positive")
    if a.workers < 1:
        p.error("--workers: must be at least 1")
    for arg in a.tool_args:
        option = arg.split("=")[0]
        if a.gallery and option in ("--layout", "--render", "--checker", "--picture-size"):
            p.error(f"--tool-args: {option} is set by --gallery (use --gallery-size for the size)")
    return a


def make_client(a):
    from dask.distributed import Client, LocalCluster
    if a.scheduler == "local":
        cluster = LocalCluster(n_workers=a.workers, threads_per_worker=1, processes=True,
                               memory_limit=f"{a.memory}MiB" if a.memory > 0 else 0,
                               dashboard_address=":0")
        return Client(cluster), cluster
    return Client(a.scheduler), None


def run(argv, client=None, on_result=None):
    """The batch; returns the exit status. `client`: a dask.distributed Client to use instead
    of --scheduler; `on_result(name, outcome, client)` is called as each mesh finishes."""
    a = parse_arguments(argv)
    from . import tools_dir
    files = _diskify.collect_mesh_files(a.inputs)
    if not files:
        raise _diskify.Error("no mesh files found")
    names = output_names(files)
    mine = [i for i in range(len(files)) if i % a.shard_count == a.shard_index]
    outdir = a.output_dir
    os.makedirs(outdir, exist_ok=True)
    ledger = Ledger(os.path.join(outdir, "batch.jsonl"))
    todo, skipped, recovered = [], 0, 0
    for i in mine:
        out = os.path.join(outdir, names[i])
        report = None if a.force else finished_report(out + ".json", outdir)
        if report is None:
            todo.append(i)
            continue
        skipped += 1
        if ledger.last_status.get(names[i]) != "ok":
            ledger.append(recovered_row(files[i], names[i], report))
            recovered += 1
    my_names = [names[i] for i in mine]
    remove_stale_temporaries(outdir, my_names)
    if not a.quiet and skipped:
        sys.stderr.write(f"[diskify.batch] {skipped} meshes already done, skipped ({recovered} "
                         "recorded from their reports)\n")

    tasks = []
    for i in todo:
        out = os.path.join(outdir, names[i])
        tasks.append({"input": files[i], "name": names[i], "out": out, "tool": a.tool,
                      "args": tool_arguments(out, a.gallery, a.gallery_size, a.tool_args),
                      "isolate": a.isolate, "tools_dir": a.tools_dir or tools_dir(),
                      "timeout": a.timeout, "memory_mb": a.memory})
    failures = 0
    cluster = None
    if tasks:
        own = client is None
        if own:
            client, cluster = make_client(a)
        try:
            from dask.distributed import as_completed
            futures = {client.submit(process_mesh, t, key=f"diskify-{t['name']}-{os.getpid()}"
                                     f"-{time.time_ns()}", pure=False): t for t in tasks}
            progress = Progress(len(tasks), a.quiet)
            for future in as_completed(futures):
                t = futures[future]
                try:
                    outcome = future.result()
                except Exception as e:  # KilledWorker: the mesh took down every worker it met
                    outcome = {"status": "crashed", "exit_code": 0, "seconds": 0.0,
                               "detail": f"the worker died each time ({type(e).__name__}: "
                                         "a crash or the memory limit)"}
                    try:
                        os.remove(t["out"] + ".json")
                    except OSError:
                        pass
                ledger.append({"input": t["input"], "name": t["name"],
                               "status": outcome["status"], "exit_code": outcome["exit_code"],
                               "seconds": outcome["seconds"], "detail": outcome["detail"],
                               "recovered": False})
                failures += outcome["status"] != "ok"
                progress.update(t["name"], outcome["status"], outcome["detail"])
                if on_result:
                    on_result(t["name"], outcome, client)
        finally:
            if own:
                client.close()
                if cluster is not None:
                    cluster.close()
    ledger.close()
    remove_stale_temporaries(outdir, my_names)
    sys.stderr.write(f"[diskify.batch] shard {a.shard_index}/{a.shard_count}: {len(tasks)} run, "
                     f"{failures} failed, {skipped} skipped\n")
    if a.gallery:
        page = _diskify.write_gallery(outdir, my_names)
        if not a.quiet:
            sys.stderr.write(f"[diskify.batch] gallery: {page}\n")
    return 0 if failures == 0 else 3


def main():
    try:
        return run(sys.argv[1:])
    except _diskify.Error as e:
        sys.stderr.write(f"diskify.batch: error: {e}\n")
        return 1


if __name__ == "__main__":
    sys.exit(main())
