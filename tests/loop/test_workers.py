"""The pipelined loop: the same report as the sequential one, and workers that never outlive it."""

import importlib
import json
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time
from dataclasses import replace
from pathlib import Path

import pytest

from tlsim.errors import TlsimError
from tlsim.loop import EgoOverride, EpisodeSpec, Resources, build, episode_report
from tlsim.loop.frames import SHM_PREFIX
from tlsim.loop.workers import WorkerError

SHM = Path("/dev/shm")
pytestmark = pytest.mark.skipif(not SHM.is_dir(), reason="needs /dev/shm (Linux) to check for leaked shared memory")


def _spec(perception, pipeline, duration_s=5.0, backend="onnx"):
    return EpisodeSpec(
        scene="cross4",
        agent="stop_line",
        perception=perception,
        backend=backend,
        seed=0,
        duration_s=duration_s,
        pipeline=pipeline,
        ego=EgoOverride(depart_s=34.0, depart_pos_m=170.0),  # 116 m before the line, 1 s into red
    )


def _comparable(spec, result, loop) -> str:
    report = episode_report(spec, result, loop)
    for key in ("wall_s", "realtime_factor", "timings_s"):
        report.pop(key)
    return json.dumps(report, sort_keys=True)


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie has exited; only its parent's wait() is missing.
    stat = Path(f"/proc/{pid}/stat")
    return stat.is_file() and stat.read_text().split(") ")[-1][0] != "Z"


def _leaked(pid: int) -> list:
    return sorted(p.name for p in SHM.glob(f"{SHM_PREFIX}{pid}-*"))


@pytest.mark.parametrize("perception", ["gt-boxes", "vitlr3"])
def test_pipelined_report_equals_sequential(perception):
    reports, detections = {}, {}
    for mode in ("off", "on"):
        spec = _spec(perception, mode)
        loop = build(spec)
        assert (loop.workers is not None) == (mode == "on")
        result = loop.run()
        reports[mode] = _comparable(spec, result, loop)
        detections[mode] = [[(d.box, d.state, d.score) for d in r.detections] for r in result.records]
    assert reports["on"] == reports["off"]
    assert detections["on"] == detections["off"]
    assert any(detections["on"])  # the comparison saw detections, not only empty frames


def test_workers_stop_at_the_end_of_an_episode_and_free_the_shared_memory():
    before = _leaked(os.getpid())
    loop = build(_spec("vitlr3", "on", duration_s=1.0))
    pids = loop.workers.pids
    assert len(pids) == 2 and all(_alive(p) for p in pids)
    loop.reset()
    assert len(_leaked(os.getpid())) == len(before) + 1  # the frame ring exists while the episode runs
    loop.run()
    assert not any(_alive(p) for p in pids)
    assert _leaked(os.getpid()) == before


class _Boom:
    name = "boom"

    def __init__(self, exc, after_steps=5):
        self.exc, self.after, self.steps = exc, after_steps, 0

    def reset(self):
        self.steps = 0

    def act(self, obs):
        self.steps += 1
        if self.steps > self.after:
            raise self.exc
        return 0.0


@pytest.mark.parametrize("exc", [RuntimeError("planner bug"), KeyboardInterrupt()])
def test_workers_stop_when_the_episode_raises(exc):
    before = _leaked(os.getpid())
    loop = build(_spec("vitlr3", "on", duration_s=5.0), agent=_Boom(exc))
    pids = loop.workers.pids
    with pytest.raises(type(exc)):
        loop.run()
    assert not any(_alive(p) for p in pids)
    assert _leaked(os.getpid()) == before


def test_shared_workers_outlive_episodes_until_resources_close():
    before = _leaked(os.getpid())
    with Resources() as res:
        first = build(_spec("gt-boxes", "on", duration_s=1.0), resources=res)
        first.run()
        pids = first.workers.pids
        assert all(_alive(p) for p in pids)  # kept for the next episode
        second = build(_spec("gt-boxes", "on", duration_s=1.0), resources=res)
        assert second.workers.pids == pids
        second.run()
    assert not any(_alive(p) for p in pids)
    assert _leaked(os.getpid()) == before


def test_a_pool_is_replaced_after_its_episodes_and_the_episode_is_the_same(monkeypatch):
    """Workers are recycled every POOL_EPISODES episodes (pybullet's EGL plugin keeps a little of
    every scene it builds); the fresh pool gives the same episode."""
    build_module = importlib.import_module("tlsim.loop.build")  # (tlsim.loop.build is also the function)
    monkeypatch.setattr(build_module, "POOL_EPISODES", 2)
    before = _leaked(os.getpid())
    spec = _spec("gt-boxes", "on", duration_s=1.0)
    reports, detections, pids = [], [], []
    with Resources() as res:
        for _ in range(3):
            loop = build(spec, resources=res)
            pids.append(loop.workers.pids)
            result = loop.run()
            reports.append(_comparable(spec, result, loop))
            detections.append([[(d.box, d.state, d.score) for d in r.detections] for r in result.records])
        assert all(_alive(p) for p in pids[2]) and not any(_alive(p) for p in pids[0])
    assert pids[0] == pids[1] != pids[2]
    assert not any(_alive(p) for p in pids[2])
    assert _leaked(os.getpid()) == before
    assert reports[2] == reports[0] and detections[2] == detections[0] and any(detections[0])


def test_a_dead_render_worker_is_a_clear_error():
    before = _leaked(os.getpid())
    loop = build(_spec("gt-boxes", "on", duration_s=5.0))
    loop.reset()
    for _ in range(3):
        loop.step()
    os.kill(loop.workers.render.pid, signal.SIGKILL)
    with pytest.raises(WorkerError, match="the render worker died"):
        for _ in range(10):
            loop.step()
    loop.close()
    assert _leaked(os.getpid()) == before


def test_closed_loop_with_its_own_workers_cannot_be_reset_after_close():
    loop = build(_spec("gt-boxes", "on", duration_s=1.0))
    loop.run()
    with pytest.raises(TlsimError, match="shut down"):
        loop.reset()


def test_ctrl_c_stops_the_workers(tmp_path):
    """Ctrl-C in a terminal, mid-episode, reaches the whole process group; the workers leave with the main process."""
    script = tmp_path / "episode.py"
    script.write_text(
        textwrap.dedent(
            """
            import faulthandler, signal, sys
            # A terminal's foreground program: a test runner started in the background (`cmd &`
            # in a script) passes SIGINT down ignored, and Python keeps it so.
            signal.signal(signal.SIGINT, signal.default_int_handler)
            faulthandler.register(signal.SIGUSR1, all_threads=True)  # the test's stack dump if it hangs
            from tlsim.loop import EpisodeSpec, build
            loop = build(EpisodeSpec(scene="cross4", perception="vitlr3", backend="onnx", duration_s=300.0, pipeline="on"))
            print(*loop.workers.pids, flush=True)
            steps = []
            def progress(rec):
                steps.append(rec)
                if len(steps) == 15:
                    print("running", flush=True)
            loop.run(progress)
            """
        )
    )
    err_path = tmp_path / "stderr.txt"
    with open(err_path, "w") as err:
        proc = subprocess.Popen(
            [sys.executable, str(script)],
            stdout=subprocess.PIPE,
            stderr=err,
            text=True,
            start_new_session=True,
        )
    try:
        line = proc.stdout.readline()
        while line and not line.replace(" ", "").strip().isdigit():  # the pids, not a library's banner
            line = proc.stdout.readline()
        pids = [int(p) for p in line.split()]
        assert len(pids) == 2, err_path.read_text()[-2000:]
        # Ctrl-C once the episode runs (15 steps delivered), not while it starts up.
        line = "-"
        while line and line.strip() != "running":  # the render worker's GL strings come first
            line = proc.stdout.readline()
        assert line, err_path.read_text()[-2000:]
        # Keep reading: a child blocked on a full stdout pipe could not exit.
        threading.Thread(target=proc.stdout.read, daemon=True).start()
        time.sleep(0.5)
        os.killpg(proc.pid, signal.SIGINT)
        try:
            assert proc.wait(60) != 0
        except subprocess.TimeoutExpired:
            os.kill(proc.pid, signal.SIGUSR1)
            time.sleep(1.0)
            pytest.fail("the interrupted episode did not exit in 60 s:\n" + err_path.read_text()[-4000:])
    finally:
        if proc.poll() is None:
            proc.kill()
    deadline = time.monotonic() + 10
    while any(_alive(p) for p in pids) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert not any(_alive(p) for p in pids)
    assert _leaked(proc.pid) == []


def test_the_render_workers_next_episode_is_a_fresh_worlds():
    """The render worker rebuilds one pybullet world per episode: an episode after another
    seed's gives the report and ViTLR's detections (which read the pixels) of one in a new worker."""
    first, second = replace(_spec("vitlr3", "on", 2.0), seed=3), replace(_spec("vitlr3", "on", 2.0), seed=4)
    with Resources() as res:
        build(first, resources=res).run()
        loop = build(second, resources=res)
        reused = loop.run()
        reused_report = _comparable(second, reused, loop)
    loop = build(second)
    fresh = loop.run()
    assert reused_report == _comparable(second, fresh, loop)
    assert [[(d.box, d.state, d.score) for d in r.detections] for r in reused.records] == [
        [(d.box, d.state, d.score) for d in r.detections] for r in fresh.records
    ]
    assert any(r.detections for r in fresh.records)
