import numpy as np

from tlsim.selector.registration import pole_shifts

UV = np.array([[300.0, 150.0], [314.0, 150.0], [200.0, 180.0]])  # two heads of pole A, one of pole B
RADIUS = np.array([20.0, 20.0, 15.0])
SIZES = np.array([30.0, 30.0, 18.0])
POLES = ["A", "A", "B"]


def test_a_pole_shows_its_shift_when_two_heads_are_detected():
    centers = UV[:2] + [28.0, 3.0]
    shifts, paired = pole_shifts(centers, np.array([31.0, 29.0]), UV, RADIUS, SIZES, POLES)
    assert np.allclose(shifts[:2], [28.0, 3.0]) and np.allclose(shifts[2], 0.0)
    assert list(paired) == [0, 1, -1]


def test_no_shift_from_one_detection_a_wrong_size_or_beyond_the_search():
    one, _ = pole_shifts(UV[:1] + [28.0, 3.0], np.array([30.0]), UV, RADIUS, SIZES, POLES)
    assert np.allclose(one, 0.0)
    # the pattern fits, but the boxes are the size of heads twice as far away (another pole)
    small, _ = pole_shifts(UV[:2] + [28.0, 3.0], np.array([15.0, 15.0]), UV, RADIUS, SIZES, POLES)
    assert np.allclose(small, 0.0)
    far, _ = pole_shifts(UV[:2] + [45.0, 0.0], np.array([30.0, 30.0]), UV, RADIUS, SIZES, POLES)
    assert np.allclose(far, 0.0)  # 45 px is beyond 1.5 radii (30 px)


def test_the_smallest_shift_that_explains_the_most_heads_wins():
    # detections of both heads, plus a third in line that would also pair with one cross
    centers = np.vstack([UV[:2] + [10.0, 0.0], [[338.0, 150.0]]])
    shifts, paired = pole_shifts(centers, np.full(3, 30.0), UV, RADIUS, SIZES, POLES)
    assert np.allclose(shifts[:2], [10.0, 0.0])
