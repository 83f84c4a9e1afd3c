"""STLD and DTLD readers, the target policy and the training dataset's augmentation."""

import json

import cv2
import numpy as np
import pytest

from tlsim.vitlr.data import (
    DatasetError,
    TargetPolicy,
    frame_window,
    load_image,
    make_targets,
    read_clips,
    read_dtld,
    read_stld,
)
from tlsim.vitlr.dataset import AugmentConfig, VitlrDataset


def test_stld_reader(stld_root):
    train, val, test = (read_stld(stld_root, s) for s in ("train", "val", "test"))
    assert (len(train), len(val), len(test)) == (4, 1, 1)
    clip = train[0]
    assert (clip.width, clip.height, len(clip.frames)) == (160, 96, 8)
    fr = clip.frames[3]
    assert fr.boxes.shape == (len(fr), 4) and fr.path.is_file()
    assert fr.flags["flicker"].any()  # frame 3 of clip 0 images head 0 dark
    assert "night" in clip.conditions
    img = load_image(fr.path)
    assert img.shape == (96, 160, 3) and img.dtype == np.uint8


def test_target_policy(stld_root):
    clip = read_stld(stld_root, "train")[1]  # 3 heads, the third 90 % hidden
    fr = clip.frames[0]
    tg = make_targets(fr, TargetPolicy(), "4")
    assert len(tg.labels) == 2 and len(tg.ignore) == 1 and tg.ignore_index.tolist() == [2]
    assert make_targets(fr, TargetPolicy(min_visibility=0.05), "4").labels.size == 3
    assert make_targets(fr, TargetPolicy(min_box_px=100), "4").labels.size == 0
    # flickered-dark lamps keep their true state
    dark = [i for i in range(len(fr)) if fr.flags["flicker"][i]]
    for frame in clip.frames:
        t = make_targets(frame, TargetPolicy(), "4")
        for j, i in enumerate(t.index):
            assert ("red", "yellow", "green", "off")[t.labels[j]] == frame.state4[i]
    del dark


def test_a_light_whose_state_is_not_seen_is_an_ignore_region(tmp_path, stld_root):
    import shutil

    root = tmp_path / "stld"
    shutil.copytree(stld_root, root)
    path = root / "clips" / read_stld(root, "train")[0].clip_id / "labels.json"
    labels = json.loads(path.read_text())
    light = labels["frames"][0]["lights"][0]
    light["lamps_in_view"], light["state_seen"] = [False, True, True], False  # cut by the top edge
    path.write_text(json.dumps(labels))
    fr = read_stld(root, "train")[0].frames[0]
    assert fr.forced_ignore.tolist() == [True] + [False] * (len(fr) - 1)
    tg = make_targets(fr, TargetPolicy(min_visibility=0.0), "4")
    assert 0 in tg.ignore_index.tolist() and 0 not in tg.index.tolist()
    assert not read_stld(stld_root, "train")[0].frames[0].forced_ignore.any()  # labels without the field


def test_frame_window_repeats_the_first_frame():
    assert frame_window(0, 3) == [0, 0, 0]
    assert frame_window(1, 3) == [0, 0, 1]
    assert frame_window(5, 3) == [3, 4, 5]
    assert frame_window(6, 3, stride=2) == [2, 4, 6]


def test_dataset_sample_and_determinism(stld_root):
    clips = read_stld(stld_root, "train")
    plain = VitlrDataset(clips, 3, (160, 96))
    s = plain[9]
    assert s.frames.shape == (3, 3, 96, 160) and s.frames.dtype == np.float32
    assert 0 <= s.frames.min() and s.frames.max() <= 1
    assert s.boxes.shape[1] == 4 and len(s.labels) == len(s.boxes)
    aug = VitlrDataset(clips, 3, (160, 96), augment=AugmentConfig(crop_w=96, crop_h=64), seed=3)
    a = aug[9]
    assert a.frames.shape == (3, 3, 64, 96)
    assert np.array_equal(a.frames, aug[9].frames)  # same seed, epoch, index -> same sample
    assert not np.array_equal(a.frames, VitlrDataset(clips, 3, (160, 96), augment=aug.augment, seed=4)[9].frames)
    aug.set_epoch(1)
    assert not np.array_equal(a.frames, aug[9].frames)
    for i in range(len(aug)):
        b = aug[i]
        assert ((b.boxes[:, 0] >= 0) & (b.boxes[:, 2] <= 96) & (b.boxes[:, 1] >= 0) & (b.boxes[:, 3] <= 64)).all()


def test_balance_oversamples_rare_states(stld_root):
    clips = read_stld(stld_root, "train")[:3]  # red 8, yellow 16, green 16, off 8 target lights
    plain = VitlrDataset(clips, 3, (160, 96))
    counts = plain.state_counts()
    assert counts.sum() == sum(len(make_targets(f, TargetPolicy(), "4").labels) for c in clips for f in c.frames)
    assert np.array_equal(plain.state_weights, np.ones(4)) and np.array_equal(
        plain.sample_weights(), np.ones(len(plain))
    )
    bal = VitlrDataset(clips, 3, (160, 96), balance=1.0)
    present = counts > 0
    # weight x count is the same for every present state at power 1: each state gets an equal share
    assert np.allclose((bal.state_weights * counts)[present], counts.max())
    assert np.allclose(bal.state_weights, [2.0, 1.0, 1.0, 2.0])
    w = bal.sample_weights()
    labels = [make_targets(clips[ci].frames[t], TargetPolicy(), "4").labels for ci, t in bal.index]
    rare = np.array([bool(np.isin(lab, [0, 3]).any()) for lab in labels])  # holds a red or an off light
    assert rare.any() and (~rare).any()
    assert (w[rare] == 2.0).all() and (w[~rare] == 1.0).all()
    # the crop centres on the rare light more often: red/off heads end up in the crop more
    crop = AugmentConfig(crop_w=40, crop_h=40, crop_on_light_prob=1.0, scale_min=1, scale_max=1)

    def rare_share(ds):
        kept = np.concatenate([ds[i].labels for i in range(len(ds))])
        return np.isin(kept, [0, 3]).mean()

    assert rare_share(VitlrDataset(clips, 3, (160, 96), augment=crop, balance=1.0)) > rare_share(
        VitlrDataset(clips, 3, (160, 96), augment=crop)
    )
    with pytest.raises(DatasetError, match="balance"):
        VitlrDataset(clips, 3, (160, 96), balance=-1.0)


#: A small crop always centred on a target light (no scaling, no flip).
_LIGHT_CROP = AugmentConfig(crop_w=32, crop_h=32, crop_on_light_prob=1.0, scale_min=1, scale_max=1, flip_prob=0.0)


def _left_share(ds) -> float:
    """Share of the left-arrow head among the lights that end up in the samples' crops."""
    kept = [a for i in range(len(ds)) for a in ds[i].arrows]
    return float(np.mean([a == "left" for a in kept]))


def test_near_weight_oversamples_near_lights(stld_root):
    clips = read_stld(stld_root, "train")[:3]
    for k, c in enumerate(clips):  # in the first two clips the head with the left arrow is near
        for f in c.frames:
            f.distance_m[:] = np.where((np.array(f.arrows) == "left") & (k < 2), 12.0, 80.0)
    assert not VitlrDataset(clips, 3, (160, 96)).weighted
    near_ds = VitlrDataset(clips, 3, (160, 96), near_weight=3.0, near_m=30.0)
    assert near_ds.weighted
    near = np.array(
        [
            bool(
                (
                    clips[ci].frames[t].distance_m[make_targets(clips[ci].frames[t], TargetPolicy(), "4").index] < 30.0
                ).any()
            )
            for ci, t in near_ds.index
        ]
    )
    assert near.any() and (~near).any()
    w = near_ds.sample_weights()
    assert (w[near] == 3.0).all() and (w[~near] == 1.0).all()
    # with balance too, a near light's weight is its state weight times the near weight
    both = VitlrDataset(clips, 3, (160, 96), balance=1.0, near_weight=3.0, near_m=30.0)
    frame = clips[0].frames[0]
    index = np.arange(len(frame.arrows))
    boost = both.light_boost(frame, index)
    assert np.allclose(boost, np.where(np.array(frame.arrows) == "left", 3.0, 1.0))
    assert np.allclose(
        both.light_weights(np.array([0, 1, 3]), np.array([3.0, 1.0, 1.0])),
        both.state_weights[[0, 1, 3]] * [3.0, 1.0, 1.0],
    )
    # the crop centres on the near light more often: it ends up in the crop more
    assert (
        _left_share(VitlrDataset(clips, 3, (160, 96), augment=_LIGHT_CROP, near_weight=5.0, near_m=30.0))
        > _left_share(VitlrDataset(clips, 3, (160, 96), augment=_LIGHT_CROP)) + 0.05
    )
    for bad in (dict(near_weight=0.5), dict(near_weight=float("nan")), dict(near_m=0.0)):
        with pytest.raises(DatasetError, match="near"):
            VitlrDataset(clips, 3, (160, 96), **bad)


def test_flicker_weight_oversamples_flicker_dark_lights(stld_root):
    clips = read_stld(stld_root, "train")[:3]
    for k, c in enumerate(clips):  # in the first two clips the head with the left arrow is flicker-dark
        for f in c.frames:
            f.flags["flicker"] = (np.array(f.arrows) == "left") & (k < 2)
    flick_ds = VitlrDataset(clips, 3, (160, 96), flicker_weight=4.0)
    assert flick_ds.weighted
    flick = np.array(
        [
            bool(
                clips[ci].frames[t].flags["flicker"][make_targets(clips[ci].frames[t], TargetPolicy(), "4").index].any()
            )
            for ci, t in flick_ds.index
        ]
    )
    assert flick.any() and (~flick).any()
    w = flick_ds.sample_weights()
    assert (w[flick] == 4.0).all() and (w[~flick] == 1.0).all()
    # the weights multiply: a near flicker-dark light weighs its state weight x near x flicker
    both = VitlrDataset(clips, 3, (160, 96), balance=1.0, near_weight=3.0, near_m=30.0, flicker_weight=2.0)
    frame = clips[0].frames[0]
    left = np.array(frame.arrows) == "left"
    assert left.any() and (~left).any()
    frame.distance_m[:] = np.where(left, 80.0, 12.0)  # the flicker-dark head far, the others near
    frame.distance_m[0] = np.nan  # unknown distance: not near
    boost = both.light_boost(frame, np.arange(len(left)))
    expected = np.where(left, 2.0, 3.0)
    expected[0] = 2.0 if left[0] else 1.0
    assert np.allclose(boost, expected)
    frame.distance_m[:] = 12.0
    assert np.allclose(both.light_boost(frame, np.arange(len(left))), np.where(left, 6.0, 3.0))
    assert np.allclose(
        both.light_weights(np.array([0, 1, 3]), np.array([6.0, 3.0, 2.0])),
        both.state_weights[[0, 1, 3]] * [6.0, 3.0, 2.0],
    )
    assert (
        _left_share(VitlrDataset(clips, 3, (160, 96), augment=_LIGHT_CROP, flicker_weight=5.0))
        > _left_share(VitlrDataset(clips, 3, (160, 96), augment=_LIGHT_CROP)) + 0.05
    )
    for bad in (0.5, float("nan")):
        with pytest.raises(DatasetError, match="flicker weight"):
            VitlrDataset(clips, 3, (160, 96), flicker_weight=bad)


def test_flip_swaps_arrows(stld_root):
    clips = read_stld(stld_root, "train")
    base = dict(brightness_ev=0, contrast=0, saturation=0, noise_std_dn=0, scale_min=1, scale_max=1, crop_w=0, crop_h=0)
    no_flip = VitlrDataset(clips, 1, (160, 96), augment=AugmentConfig(flip_prob=0.0, **base))[0]
    flip = VitlrDataset(clips, 1, (160, 96), augment=AugmentConfig(flip_prob=1.0, **base))[0]
    assert np.allclose(flip.frames[0], no_flip.frames[0][:, :, ::-1], atol=1e-6)
    assert np.allclose(flip.boxes[:, [2, 0]], 160 - no_flip.boxes[:, [0, 2]])
    swap = {"left": "right", "right": "left"}
    assert flip.arrows == [swap.get(a, a) for a in no_flip.arrows]
    # photometric jitter is the same for all frames of a sample
    jit = VitlrDataset(clips, 3, (160, 96), augment=AugmentConfig(noise_std_dn=0, crop_w=0, crop_h=0), seed=1)[0]
    assert np.allclose(jit.frames[0], jit.frames[1]) and np.allclose(jit.frames[1], jit.frames[2])  # t=0 repeats


def test_reader_errors(tmp_path):
    with pytest.raises(DatasetError, match="does not exist"):
        read_stld(tmp_path / "nope", "train")
    (tmp_path / "splits.json").write_text("{not json")
    with pytest.raises(DatasetError, match="malformed JSON"):
        read_stld(tmp_path, "train")
    with pytest.raises(DatasetError, match="data format"):
        read_clips(tmp_path, "train", "kitti")


def _bayer_tiff(path, w=64, h=32):
    """A 12-bit GB Bayer raw like DTLD's _k0.tiff: a red block top left, grey elsewhere."""
    rgb = np.full((h, w, 3), 1000, np.uint16)
    rgb[:16, :16] = (3500, 200, 200)
    raw = np.zeros((h, w), np.uint16)
    # the mosaic that OpenCV's COLOR_BAYER_GB2BGR (what dtld_parsing uses) decodes:
    # row 0 = G R G R ..., row 1 = B G B G ... (OpenCV names patterns from the second pixel)
    raw[0::2, 0::2] = rgb[0::2, 0::2, 1]
    raw[0::2, 1::2] = rgb[0::2, 1::2, 0]
    raw[1::2, 0::2] = rgb[1::2, 0::2, 2]
    raw[1::2, 1::2] = rgb[1::2, 1::2, 1]
    path.parent.mkdir(parents=True, exist_ok=True)
    assert cv2.imwrite(str(path), raw)


def _dtld_label(x, y, w, h, state, **attrs):
    a = {
        "direction": "front",
        "occlusion": "not_occluded",
        "relevance": "relevant",
        "orientation": "vertical",
        "aspects": "three_aspects",
        "state": state,
        "pictogram": "circle",
        "reflection": "not_reflected",
    }
    a.update(attrs)
    return {"x": x, "y": y, "w": w, "h": h, "unique_id": 1, "track_id": "t1", "attributes": a}


def test_dtld_reader(tmp_path):
    # The label file lists absolute paths of the machine that made it; images moved to tmp_path.
    seq_a, seq_b = "Berlin/Berlin1/2015-04-17_10-50-05", "Koeln/Koeln2/2015-04-21_13-01-02"
    images = []
    for seq, stamps in ((seq_a, (2.0, 1.0)), (seq_b, (5.0,))):
        for ts in stamps:
            name = f"DE_BBBR667_{ts:.0f}_k0.tiff"
            _bayer_tiff(tmp_path / seq / name)
            images.append(
                {
                    "image_path": f"/data/DTLD/{seq}/{name}",
                    "disparity_image_path": f"/data/DTLD/{seq}/x_nativeV2.tiff",
                    "time_stamp": ts,
                    "velocity": 3.2,
                    "yaw_rate": 0.01,
                    "labels": [
                        _dtld_label(2, 2, 6, 14, "red_yellow"),
                        _dtld_label(30, 4, 5, 12, "green", occlusion="occluded"),
                        _dtld_label(45, 3, 5, 12, "red", direction="back"),
                        _dtld_label(55, 3, 5, 12, "unknown", pictogram="arrow_left"),
                    ],
                }
            )
    (tmp_path / "DTLD_labels_v2.0").mkdir()
    (tmp_path / "DTLD_labels_v2.0" / "Berlin.json").write_text(json.dumps({"images": images}))
    (tmp_path / "splits.json").write_text(json.dumps({"train": [seq_a], "val": [], "test": [seq_b]}))
    train = read_dtld(tmp_path, "train")
    assert [c.clip_id for c in train] == [seq_a] and len(train[0].frames) == 2
    clip = train[0]
    assert (clip.width, clip.height) == (64, 32)
    assert clip.frames[0].path.name.startswith("DE_BBBR667_1")  # sorted by time stamp
    fr = clip.frames[0]
    assert fr.boxes[0].tolist() == [2, 2, 8, 16]
    assert fr.state4 == ["red", "green", "red", None] and fr.state6 == ["red_yellow", "green", "red", "unknown"]
    assert fr.arrows[3] == "left" and fr.flags["occluded"].tolist() == [False, True, False, False]
    t4 = make_targets(fr, TargetPolicy(), "4")
    assert t4.labels.tolist() == [0, 2] and t4.ignore_index.tolist() == [2, 3]  # back side + unknown ignored
    t6 = make_targets(fr, TargetPolicy(), "6")
    assert t6.labels.tolist() == [2, 3, 5]  # red_yellow, green, unknown
    img = load_image(fr.path, clip.image_format)
    assert img.shape == (32, 64, 3) and img[8, 8, 0] > 150 and img[8, 8, 1] < 40 and abs(int(img[24, 40, 0]) - 62) < 4
    assert [c.clip_id for c in read_clips(tmp_path, "test", "dtld")] == [seq_b]
    ds = VitlrDataset(train, 3, (160, 96), state_set="6")
    s = ds[1]
    assert s.frames.shape == (3, 3, 96, 160) and s.labels.tolist() == [2, 3, 5]
    assert s.boxes[0] == pytest.approx(np.array([2, 2, 8, 16]) * 2.5)  # letterbox 64x32 -> 160x80


def test_dtld_reader_errors(tmp_path):
    with pytest.raises(DatasetError, match="no DTLD label"):
        read_dtld(tmp_path, "train")
    (tmp_path / "a.json").write_text(json.dumps({"imgs": []}))
    with pytest.raises(DatasetError, match="not a DTLD v2 label file"):
        read_dtld(tmp_path, "train")
