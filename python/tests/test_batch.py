"""python3 -m diskify.batch on a LocalCluster of 2 worker processes: every good mesh done, a
broken file recorded as failed, the same outputs as diskify-batch, resume, a killed worker."""

import json
import os
import pathlib
import signal
import subprocess
import sys

import pytest

import diskify
from conftest import SPOT, grid, shared_meshes, torus

distributed = pytest.importorskip("distributed")
from diskify import batch  # noqa: E402


@pytest.fixture(scope="module")
def inputs(tmp_path_factory):
    """The shared meshes' manifest (or, on a plain clone, spot and two meshes made here) plus a
    broken file (a face naming a vertex that does not exist)."""
    folder = tmp_path_factory.mktemp("inputs")
    broken = folder / "broken.obj"
    broken.write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 7\n")
    if shared_meshes() is not None:
        return [str(shared_meshes() / "MANIFEST.tsv"), str(broken)]
    for name, (V, F) in {"grid": grid(6, 5), "torus": torus()}.items():
        r = diskify.segment(V, F, quiet=True)
        diskify.write(folder / f"{name}.obj", r)
    return [str(SPOT), str(folder / "grid.obj"), str(folder / "torus.obj"), str(broken)]


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as c:
        with distributed.Client(c) as client:
            yield client


def rows(outdir):
    with open(outdir / "batch.jsonl") as f:
        return [json.loads(line) for line in f]


def comparable(outdir):
    """Every file of a batch as it should be equal between batches: bytes, except the reports
    (without seconds and huge_pages, with OUTDIR removed from the paths) and batch.jsonl (rows
    without seconds, in name order, with the keys diskify-batch writes)."""
    files = {}
    for p in sorted(outdir.iterdir()):
        if p.name == "batch.jsonl":
            keys = ("input", "name", "status", "exit_code", "detail")
            files[p.name] = sorted(tuple(r[k] for k in keys) for r in rows(outdir))
        elif p.suffix == ".json":
            report = json.loads(p.read_text().replace(str(outdir), "OUTDIR"))
            report.pop("seconds")
            report.pop("huge_pages")  # the tools' processes use huge pages, the module's may not
            files[p.name] = report
        else:
            files[p.name] = p.read_bytes()
    return files


@pytest.fixture(scope="module")
def reference(inputs, tools_dir, tmp_path_factory):
    """diskify-batch -j2 on the same inputs."""
    outdir = tmp_path_factory.mktemp("reference")
    code = subprocess.run([str(tools_dir / "diskify-batch")] + inputs +
                          ["-o", str(outdir), "-j", "2", "-q"]).returncode
    assert code == 3  # the broken file
    return outdir


def expected_names(inputs):
    return sorted(batch.output_names(diskify._diskify.collect_mesh_files(inputs)))


@pytest.mark.parametrize("isolate", [False, True], ids=["module", "isolate"])
def test_batch_matches_diskify_batch_and_resumes(isolate, inputs, reference, cluster, tmp_path,
                                                 tools_dir):
    outdir = tmp_path / "out"
    args = inputs + ["-o", str(outdir), "-q"] + (["--isolate", "--tools-dir", str(tools_dir)]
                                                 if isolate else [])
    assert batch.run(args, client=cluster) == 3
    ledger = rows(outdir)
    names = expected_names(inputs)
    # Every mesh once; every good one ok, the broken one failed with the tool's error line.
    assert sorted(r["name"] for r in ledger) == names
    for r in ledger:
        assert r["status"] == ("failed" if r["name"] == "broken" else "ok"), r
    broken = next(r for r in ledger if r["name"] == "broken")
    assert broken["exit_code"] == 1
    assert broken["detail"].startswith("diskify-segment: error: ") and "broken.obj" in \
        broken["detail"]
    assert not (outdir / "broken.json").exists()
    # The same outputs as diskify-batch.
    assert comparable(outdir) == comparable(reference)

    # A rerun skips the finished meshes and runs the broken one again.
    before = {p.name: p.stat().st_mtime_ns for p in outdir.iterdir() if p.suffix == ".obj"}
    assert batch.run(args, client=cluster) == 3
    again = rows(outdir)[len(ledger):]
    assert [r["name"] for r in again] == ["broken"] and again[0]["status"] == "failed"
    after = {p.name: p.stat().st_mtime_ns for p in outdir.iterdir() if p.suffix == ".obj"}
    assert before == after


def test_a_killed_worker_loses_no_mesh(inputs, reference, tmp_path):
    """SIGKILL a worker that holds tasks as the first mesh finishes: its tasks run again on the
    restarted or the other worker, and every mesh is recorded once, as without the kill."""
    killed = []

    def kill_one(name, outcome, client):
        if killed:
            return
        busy = [w for w, keys in client.processing().items() if keys]
        if not busy:
            return
        pid = client.run(os.getpid, workers=[busy[0]])[busy[0]]
        os.kill(pid, signal.SIGKILL)
        killed.append(pid)

    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  dashboard_address=":0") as c, distributed.Client(c) as client:
        outdir = tmp_path / "out"
        assert batch.run(inputs + ["-o", str(outdir), "-q"], client=client,
                         on_result=kill_one) == 3
    assert killed, "no worker was busy when the first mesh finished"
    ledger = rows(outdir)
    assert sorted(r["name"] for r in ledger) == expected_names(inputs)
    assert [r["name"] for r in ledger if r["status"] != "ok"] == ["broken"]
    assert comparable(outdir) == comparable(reference)  # no temporary left, nothing missing


def test_a_batch_killed_between_a_mesh_and_its_row_is_recorded(inputs, reference, cluster,
                                                               tmp_path):
    """Finished meshes without a row (the driver died before writing it) get one from their
    report on the rerun; a partial last row is ended, not merged with the next."""
    outdir = tmp_path / "out"
    assert batch.run(inputs + ["-o", str(outdir), "-q"], client=cluster) == 3
    lines = (outdir / "batch.jsonl").read_text().splitlines()
    (outdir / "batch.jsonl").write_text("\n".join(lines[:2]) + "\n" + lines[2][:10])
    (outdir / "spot.obj.tmp-999999").write_text("a killed worker's temporary")
    assert batch.run(inputs + ["-o", str(outdir), "-q"], client=cluster) == 3
    ledger = [json.loads(line) for line in (outdir / "batch.jsonl").read_text().splitlines()
              if line.startswith("{") and line.endswith("}")]
    done = {r["name"] for r in ledger if r["status"] == "ok"}
    assert done == set(expected_names(inputs)) - {"broken"}
    assert sum(r["recovered"] for r in ledger) == len(done) - sum(
        1 for line in lines[:2] if json.loads(line)["status"] == "ok")
    assert not (outdir / "spot.obj.tmp-999999").exists()


def test_command_line(inputs, tmp_path, tools_dir):
    """python3 -m diskify.batch with its own LocalCluster: exit status, progress on stderr."""
    outdir = tmp_path / "out"
    env = dict(os.environ, DISKIFY_TOOLS_DIR=str(tools_dir))
    one = [i for i in inputs if i.endswith("broken.obj")] + [str(SPOT)]
    p = subprocess.run([sys.executable, "-m", "diskify.batch"] + one +
                       ["-o", str(outdir), "--scheduler", "local", "--workers", "2",
                        "--tool", "cut", "--tool-args=--param", "--tool-args=mvc"],
                       env=env, capture_output=True, text=True, timeout=600)
    assert p.returncode == 3, p.stderr
    assert "[diskify.batch] 2/2" in p.stderr or "[diskify.batch] 1/2" in p.stderr
    report = json.loads((outdir / "spot.json").read_text())
    assert report["tool"] == "diskify-cut" and report["parameterization"]["method"] == "mvc"
    p = subprocess.run([sys.executable, "-m", "diskify.batch", str(SPOT), "-o", str(outdir),
                        "--shard", "2/2"], env=env, capture_output=True, text=True)
    assert p.returncode == 2 and "--shard: expected I/N" in p.stderr
    (tmp_path / "empty").mkdir()
    p = subprocess.run([sys.executable, "-m", "diskify.batch", str(tmp_path / "empty"), "-o",
                        str(outdir)], env=env, capture_output=True, text=True)
    assert p.returncode == 1 and "no mesh files found" in p.stderr
