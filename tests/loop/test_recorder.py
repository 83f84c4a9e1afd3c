"""The recorder: progress hooks, the one video-frame composer, episode.mp4, profile.png and report.json."""

import json

import cv2
import numpy as np

from tlsim.loop import EgoOverride, EpisodeSpec, Outputs, build, compose_frame, record


def test_record_writes_the_outputs_and_calls_hooks(tmp_path):
    spec = EpisodeSpec(
        scene="cross4",
        agent="stop_line",
        perception="gt-boxes",
        seed=0,
        duration_s=2.0,
        ego=EgoOverride(depart_s=34.0, depart_pos_m=170.0),
        outputs=Outputs(folder=str(tmp_path)),
    )
    loop = build(spec)
    seen = []
    result, report = record(loop, spec, hooks=[lambda rec, lp: seen.append((rec.frame is not None, lp is loop))])
    assert seen and all(seen_frame and same for seen_frame, same in seen) and len(seen) == len(result.records)
    on_disk = json.loads((tmp_path / "report.json").read_text())
    assert on_disk == json.loads(json.dumps(report))
    assert report["perception"] == "gt-boxes" and report["backend"] is None and report["conditions"] == "scene"
    assert (tmp_path / "profile.png").read_bytes()[:4] == b"\x89PNG"
    cap = cv2.VideoCapture(str(tmp_path / "episode.mp4"))
    ok, frame = cap.read()
    assert ok and frame.shape == (384, 900, 3) and cap.get(cv2.CAP_PROP_FRAME_COUNT) == len(result.records)
    assert all(r.frame is None for r in result.records)  # streamed, then dropped


def test_no_folder_writes_nothing_and_no_camera_no_video(tmp_path):
    spec = EpisodeSpec(
        scene="cross4",
        agent="oracle",
        perception="none",
        seed=0,
        duration_s=2.0,
        outputs=Outputs(folder=str(tmp_path / "run")),
    )
    result, report = record(build(spec), spec)
    assert sorted(p.name for p in (tmp_path / "run").iterdir()) == ["profile.png", "report.json"]
    assert report["selector_accuracy"] is None and "npu" not in report
    quiet = EpisodeSpec(scene="cross4", agent="oracle", perception="none", seed=0, duration_s=1.0)
    record(build(quiet), quiet)
    assert not (tmp_path / "quiet").exists()


def test_compose_frame_is_camera_beside_top_down():
    spec = EpisodeSpec(
        scene="cross4",
        agent="stop_line",
        perception="gt-boxes",
        seed=0,
        duration_s=1.0,
        outputs=Outputs(keep_frames=True),
    )
    result = build(spec).run()
    rec = result.records[-1]
    frame = compose_frame(build(spec).hdmap, rec)
    assert frame.shape == (384, 900, 3) and frame.dtype == np.uint8
    # The camera part is the frame's image (BGR) under the overlay's text bars.
    cam = cv2.cvtColor(rec.frame.image, cv2.COLOR_RGB2BGR)
    assert np.mean(np.abs(frame[40:340, :640].astype(int) - cam[40:340].astype(int))) < 5
