"""Demonstrations: validation, CSV I/O, smoothing, resampling at equal steps of path length."""
from __future__ import annotations

import numpy as np
import pytest

from geodmp_drake import quaternion as quat
from geodmp_drake.demonstration import CSV_COLUMNS, Demonstration, read_csv, write_csv
from geodmp_drake.phase import pose_path_length
from geodmp_drake.resampling import resample_by_length
from geodmp_drake.smoothing import smooth

from conftest import all_finite, assert_same_rotation, rest_profile, rotation_about

IDENTITY = np.array([1.0, 0.0, 0.0, 0.0])


def simple_demo(k=50, duration=1.0, force=True):
    t = np.linspace(0.0, duration, k)
    s = rest_profile(k)
    p = np.column_stack([0.1 * s, 0.02 * s, np.zeros(k)])
    q = rotation_about([0, 0, 1], 0.5 * s)
    return Demonstration(t, p, q, 10.0 + s if force else None)


def noisy_line(rate, seed=1, noise=5e-5, length=0.1):
    """A 100 mm line with 0.5 s rests at both ends and a smooth speed profile, sampled at ``rate``, noisy."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, 5.0, 1.0 / rate)
    u = np.clip((t - 0.5) / 4.0, 0.0, 1.0)
    u = 0.5 - 0.5 * np.cos(np.pi * u)
    p = np.column_stack([length * u, np.zeros_like(u), np.zeros_like(u)]) + rng.normal(0.0, noise, (len(t), 3))
    return Demonstration(t, p, np.tile(IDENTITY, (len(t), 1)), np.full(len(t), 5.0))


# ---------------------------------------------------------------- construction and validation ------------------------

def test_valid_demonstration_is_stored_read_only_and_force_defaults_to_zero():
    d = simple_demo(force=False)
    assert len(d) == 50
    assert d.duration == pytest.approx(1.0)
    np.testing.assert_array_equal(d.force, np.zeros(50))
    for arr in (d.t, d.position, d.quaternion, d.force):
        assert not arr.flags.writeable
    with pytest.raises(ValueError):
        d.position[0, 0] = 1.0


def test_construction_does_not_modify_the_callers_arrays():
    t = np.linspace(0, 1, 5)
    p = np.zeros((5, 3))
    q = np.tile(IDENTITY, (5, 1))
    q[2] *= -1.0
    q[3] *= 1.002
    before = q.copy()
    d = Demonstration(t, p, q)
    np.testing.assert_array_equal(q, before)
    assert q.flags.writeable
    assert np.all(d.quaternion[:, 0] > 0.0)


@pytest.mark.parametrize("field", ["t", "position", "quaternion", "force"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_values_are_refused_naming_the_field(field, bad):
    k = 20
    args = dict(t=np.linspace(0, 1, k), position=np.zeros((k, 3)), quaternion=np.tile(IDENTITY, (k, 1)),
                force=np.ones(k))
    arr = np.array(args[field], dtype=float)
    arr.reshape(-1)[7] = bad
    args[field] = arr
    with pytest.raises(ValueError, match=rf"^{field}: ") as exc:
        Demonstration(**args)
    assert "finite" in str(exc.value)


@pytest.mark.parametrize("t", [[0.0, 0.1, 0.1, 0.3], [0.0, 0.2, 0.1, 0.3], [0.3, 0.2, 0.1, 0.0]])
def test_non_increasing_times_are_refused(t):
    with pytest.raises(ValueError, match=r"^t: .*strictly increasing"):
        Demonstration(np.array(t), np.zeros((4, 3)), np.tile(IDENTITY, (4, 1)))


def test_a_single_sample_is_refused():
    with pytest.raises(ValueError, match=r"^t: .*at least 2"):
        Demonstration(np.array([0.0]), np.zeros((1, 3)), np.tile(IDENTITY, (1, 1)))


@pytest.mark.parametrize(
    "field, value",
    [
        ("position", np.zeros((9, 3))),
        ("position", np.zeros((10, 2))),
        ("position", np.zeros(30)),
        ("quaternion", np.tile(IDENTITY, (11, 1))),
        ("quaternion", np.zeros((10, 3))),
        ("quaternion", IDENTITY),
        ("force", np.zeros(9)),
        ("force", np.zeros((10, 1))),
        ("t", np.linspace(0, 1, 10)[:, None]),
    ],
)
def test_mismatched_lengths_and_shapes_are_refused_naming_the_field(field, value):
    k = 10
    args = dict(t=np.linspace(0, 1, k), position=np.zeros((k, 3)), quaternion=np.tile(IDENTITY, (k, 1)),
                force=np.zeros(k))
    args[field] = value
    with pytest.raises(ValueError, match=rf"^{field}: "):
        Demonstration(**args)


@pytest.mark.parametrize("scale", [0.5, 0.98, 1.02, 2.0, 0.0])
def test_far_from_unit_quaternions_are_refused(scale):
    q = np.tile(IDENTITY, (10, 1))
    q[4] *= scale
    with pytest.raises(ValueError, match=r"^quaternion: .*unit.*row 4"):
        Demonstration(np.linspace(0, 1, 10), np.zeros((10, 3)), q)


def test_small_norm_deviations_are_normalized():
    q = rotation_about([1, 1, 0], np.linspace(0, 1, 10)) * np.linspace(0.995, 1.005, 10)[:, None]
    d = Demonstration(np.linspace(0, 1, 10), np.zeros((10, 3)), q)
    np.testing.assert_allclose(np.linalg.norm(d.quaternion, axis=1), 1.0, atol=1e-15)
    assert_same_rotation(d.quaternion, q / np.linalg.norm(q, axis=1)[:, None], atol=1e-12)


def test_sign_flips_are_made_continuous_not_refused():
    q = rotation_about([0, 1, 0], np.linspace(0, 2.5, 30))
    flipped = q * np.where(np.arange(30) % 3 == 1, -1.0, 1.0)[:, None]
    d = Demonstration(np.linspace(0, 1, 30), np.zeros((30, 3)), flipped)
    assert np.all(np.einsum("ij,ij->i", d.quaternion[1:], d.quaternion[:-1]) > 0.0)
    np.testing.assert_allclose(d.quaternion, q, atol=1e-15)


def test_a_full_turn_through_the_double_cover_stays_continuous():
    # the quaternion of a 2 pi rotation is -1: a continuous demo passes through w = -1, and that is fine
    q = rotation_about([0, 0, 1], np.linspace(0, 2 * np.pi, 100))
    d = Demonstration(np.linspace(0, 1, 100), np.zeros((100, 3)), q)
    np.testing.assert_allclose(d.quaternion[-1], -IDENTITY, atol=1e-12)
    assert np.linalg.norm(np.diff(d.quaternion, axis=0), axis=1).max() < 0.05


# ---------------------------------------------------------------- CSV -------------------------------------------------

def test_csv_round_trip_is_exact(tmp_path):
    d = simple_demo()
    path = tmp_path / "demo.csv"
    write_csv(path, d)
    assert path.read_text().splitlines()[0] == ",".join(CSV_COLUMNS)
    (back,) = read_csv(path)
    for name in ("t", "position", "quaternion", "force"):
        np.testing.assert_array_equal(getattr(back, name), getattr(d, name))


def test_csv_round_trip_of_several_demonstrations_uses_a_demo_column(tmp_path):
    demos = [simple_demo(30, 1.0), simple_demo(45, 2.0), simple_demo(12, 0.5)]
    path = tmp_path / "many.csv"
    write_csv(path, demos)
    header = path.read_text().splitlines()[0].split(",")
    assert header == CSV_COLUMNS + ["demo"]
    back = read_csv(path)
    assert [len(b) for b in back] == [30, 45, 12]
    for a, b in zip(demos, back):
        np.testing.assert_array_equal(a.t, b.t)
        np.testing.assert_array_equal(a.position, b.position)
        np.testing.assert_array_equal(a.quaternion, b.quaternion)
        np.testing.assert_array_equal(a.force, b.force)


def test_a_list_of_one_demonstration_round_trips_as_a_list(tmp_path):
    path = tmp_path / "one.csv"
    write_csv(path, [simple_demo()])
    assert len(read_csv(path)) == 1


def test_csv_with_reordered_columns_extra_columns_and_spaces(tmp_path):
    d = simple_demo(20)
    path = tmp_path / "odd.csv"
    cols = ["f", " qz", "extra", "x", "t", "qw", "y", "qx", "z ", "qy"]
    rows = [",".join(cols)]
    for k in range(len(d)):
        val = {"t": d.t[k], "x": d.position[k, 0], "y": d.position[k, 1], "z": d.position[k, 2],
               "qw": d.quaternion[k, 0], "qx": d.quaternion[k, 1], "qy": d.quaternion[k, 2],
               "qz": d.quaternion[k, 3], "f": d.force[k], "extra": 99.0}
        rows.append(",".join(repr(float(val[c.strip()])) for c in cols))
    path.write_text("\n".join(rows) + "\n")
    (back,) = read_csv(path)
    np.testing.assert_array_equal(back.position, d.position)
    np.testing.assert_array_equal(back.quaternion, d.quaternion)
    np.testing.assert_array_equal(back.force, d.force)


def _write(tmp_path, text, name="bad.csv"):
    p = tmp_path / name
    p.write_text(text)
    return p


def _good_rows(k=5):
    return "\n".join(f"{0.1 * i},0,0,0,1,0,0,0,1" for i in range(k))


@pytest.mark.parametrize(
    "text, fragment",
    [
        ("", "empty"),
        ("t,x,y,z,qw,qx,qy,qz\n" + _good_rows(), "missing ['f']"),
        ("time,x,y,z,qw,qx,qy,qz,f\n" + _good_rows(), "missing ['t']"),
        ("t,x,y,z,qw,qx,qy,qz,f\n0,0,0,0,1,0,0,0,1\n0.1,0,abc,0,1,0,0,0,1\n", "numeric"),
        ("t,x,y,z,qw,qx,qy,qz,f\n0,0,0,0,1,0,0,0,1\n0.1,0,,0,1,0,0,0,1\n", "numeric"),
        ("t,x,y,z,qw,qx,qy,qz,f\n0,0,0,0,1,0,0,0,1\n", "at least 2"),
        ("t,x,y,z,qw,qx,qy,qz,f\n", "at least 2"),
        ("t,x,y,z,qw,qx,qy,qz,f\n0,0,0,0,1,0,0,0,1\n0.1,0,0,0,1,0,0\n", ""),
        ("t,x,y,z,qw,qx,qy,qz,f\n0,0,0,0,1,0,0,0,1\n0.1,0,nan,0,1,0,0,0,1\n", "position: expected finite"),
        ("t,x,y,z,qw,qx,qy,qz,f\n0,0,0,0,1,0,0,0,1\n0,0,0,0,1,0,0,0,1\n", "t: expected strictly increasing"),
        ("t,x,y,z,qw,qx,qy,qz,f\n0,0,0,0,1,0,0,0,1\n0.1,0,0,0,0.5,0,0,0,1\n", "quaternion: expected unit"),
        ("t,x,y,z,qw,qx,qy,qz,f,demo\n0,0,0,0,1,0,0,0,1,0\n0.1,0,0,0,1,0,0,0,1,0.5\n", "demo: expected integer"),
    ],
)
def test_bad_csv_files_raise_value_error_naming_the_file(tmp_path, text, fragment):
    path = _write(tmp_path, text)
    with pytest.raises(ValueError) as exc:
        read_csv(path)
    msg = str(exc.value)
    assert str(path) in msg
    assert fragment in msg


def test_missing_csv_file_raises_value_error(tmp_path):
    with pytest.raises(ValueError, match=r"^path: .*existing"):
        read_csv(tmp_path / "nope.csv")
    with pytest.raises(ValueError, match=r"^path: "):
        read_csv(tmp_path)  # a directory


def test_a_demonstration_too_short_inside_a_multi_demo_file_is_reported(tmp_path):
    text = "t,x,y,z,qw,qx,qy,qz,f,demo\n" + "\n".join(
        [f"{0.1 * i},0,0,0,1,0,0,0,1,0" for i in range(4)] + ["0,0,0,0,1,0,0,0,1,1"])
    path = _write(tmp_path, text)
    with pytest.raises(ValueError, match="at least 2"):
        read_csv(path)


# ---------------------------------------------------------------- smooth ----------------------------------------------

def test_smooth_keeps_a_straight_constant_speed_line():
    t = np.arange(0.0, 2.0, 0.01)
    v = np.array([0.02, -0.01, 0.005])
    d = Demonstration(t, np.outer(t, v) + [0.6, 0.0, 0.2], np.tile(IDENTITY, (len(t), 1)), np.full(len(t), 3.0))
    s = smooth(d, 0.05)
    np.testing.assert_array_equal(s.t, d.t)
    # every point stays on the line
    rel = s.position - [0.6, 0.0, 0.2]
    off_line = rel - np.outer(rel @ v / (v @ v), v)
    assert np.abs(off_line).max() < 1e-15
    # constant speed away from the ends (4 sigma of the kernel)
    inner = slice(25, -25)
    np.testing.assert_allclose(s.position[inner], d.position[inner], atol=1e-12)
    np.testing.assert_allclose(s.force, 3.0, atol=1e-12)
    assert_same_rotation(s.quaternion, d.quaternion, atol=1e-12)


def test_smooth_keeps_end_points_of_a_motion_at_rest_and_reduces_noise():
    d = noisy_line(1000.0)
    clean = noisy_line(1000.0, noise=0.0)
    s = smooth(d, 0.05)
    err_raw = np.abs(d.position - clean.position).max()
    inner = slice(200, -200)
    err = np.abs(s.position[inner] - smooth(clean, 0.05).position[inner]).max()  # what is left of the noise
    assert err < 0.1 * err_raw
    # the end points are averaged like the rest (edge padding by repetition would keep half of the end sample's
    # noise, std 5e-5 m here, in the start and goal of everything learned from the demonstration)
    for seed in range(5):
        ends = smooth(noisy_line(1000.0, seed=seed), 0.05).position[[0, -1]]
        np.testing.assert_allclose(ends, clean.position[[0, -1]], atol=2e-5)
    np.testing.assert_allclose(smooth(clean, 0.05).position[[0, -1]], clean.position[[0, -1]], atol=1e-12)


def test_smooth_is_the_same_at_100hz_and_1khz():
    a = smooth(noisy_line(100.0, noise=0.0), 0.05)
    b = smooth(noisy_line(1000.0, noise=0.0), 0.05)
    np.testing.assert_allclose(np.interp(a.t, b.t, b.position[:, 0]), a.position[:, 0], atol=2e-5)


def test_smooth_orientation_stays_unit_and_continuous():
    rng = np.random.default_rng(3)
    t = np.arange(0, 3, 0.001)
    q = rotation_about([0, 0, 1], np.linspace(0, 3.5, len(t)))  # passes the half turn
    q = quat.multiply(quat.from_rotation_vector(rng.normal(0, np.deg2rad(0.05), (len(t), 3))), q)
    q[::7] *= -1.0
    s = smooth(Demonstration(t, np.zeros((len(t), 3)), q), 0.05)
    np.testing.assert_allclose(np.linalg.norm(s.quaternion, axis=1), 1.0, atol=1e-12)
    true = rotation_about([0, 0, 1], np.linspace(0, 3.5, len(t)))
    inner = slice(250, -250)  # beyond the 4-sigma reach of the end padding (this motion does not start at rest)
    assert np.rad2deg(quat.distance(s.quaternion[inner], true[inner]).max()) < 0.02


def test_smooth_of_non_uniform_sampling_resamples_to_the_median_step():
    t = np.cumsum(np.r_[0.0, np.where(np.arange(199) % 10 == 0, 0.02, 0.01)])
    d = Demonstration(t, np.outer(t, [0.01, 0, 0]), np.tile(IDENTITY, (len(t), 1)))
    s = smooth(d, 0.05)
    np.testing.assert_allclose(np.diff(s.t), 0.01, rtol=1e-9)
    assert s.t[0] == t[0] and s.t[-1] <= t[-1]
    np.testing.assert_allclose(s.position[30:-30, 0], 0.01 * s.t[30:-30], atol=1e-12)


def test_smooth_with_zero_time_constant_returns_the_input():
    d = simple_demo()
    assert smooth(d, 0.0) is d


@pytest.mark.parametrize("tc", [-0.1, np.nan, np.inf])
def test_smooth_refuses_bad_time_constants(tc):
    with pytest.raises(ValueError, match=r"^time_constant: "):
        smooth(simple_demo(), tc)


# ---------------------------------------------------------------- resample_by_length ----------------------------------

@pytest.mark.parametrize("rate", [100.0, 1000.0])
def test_noisy_100mm_line_measures_100mm_after_smoothing(rate):
    d = noisy_line(rate)
    raw = np.linalg.norm(np.diff(d.position, axis=0), axis=1).sum()
    assert raw > 0.11  # the pitfall: noise inflates the raw length, more at 1 kHz
    s = resample_by_length(smooth(d, 0.05), 500)
    assert s.arc_length == pytest.approx(0.1, rel=0.01)
    assert s.length == pytest.approx(0.1, rel=0.01)
    assert s.geodesic_length < np.deg2rad(0.01)


def test_raw_noise_inflates_the_length_more_at_1khz():
    raw = [np.linalg.norm(np.diff(noisy_line(r).position, axis=0), axis=1).sum() for r in (100.0, 1000.0)]
    assert raw[1] > 3.0 * raw[0]
    # resampling without smoothing does not fix it (the reason smooth comes first)
    assert resample_by_length(noisy_line(1000.0), 200).arc_length > 0.3


def test_resampled_steps_have_equal_length_on_a_known_path():
    # Uneven speed along a straight line: the resampled points are equally spaced along it.
    t = np.linspace(0.0, 3.0, 600)
    u = rest_profile(600) ** 2  # slow start, fast end
    p = np.column_stack([0.12 * u, 0.05 * u, np.zeros_like(u)])
    s = resample_by_length(Demonstration(t, p, np.tile(IDENTITY, (600, 1))), 300)
    np.testing.assert_allclose(s.sigma, np.linspace(0, 1, 300))
    total = np.hypot(0.12, 0.05)
    expected = np.outer(s.sigma * total, [0.12, 0.05, 0.0]) / total
    np.testing.assert_allclose(s.position, expected, atol=1e-3 * total)
    steps = np.linalg.norm(np.diff(s.position, axis=0), axis=1)
    np.testing.assert_allclose(steps[5:-5], total / 299, rtol=0.01)
    assert s.length == pytest.approx(total, rel=1e-6)


def test_resampled_steps_have_equal_pose_path_length_on_a_curved_path_with_rotation(chamfer_100):
    s = resample_by_length(smooth(chamfer_100, 0.05), 1000, length_scale=0.1)
    steps = np.diff(pose_path_length(s.position, s.quaternion, 0.1))
    mean = s.length / 999
    assert np.all(np.abs(steps[10:-10] - mean) < 0.05 * mean)
    assert steps.sum() == pytest.approx(s.length, rel=0.01)


def test_resampled_ends_are_the_demonstrated_ends(chamfer_100):
    sm = smooth(chamfer_100, 0.05)
    for n in (200, 2000):
        s = resample_by_length(sm, n)
        assert np.linalg.norm(s.position[0] - sm.position[0]) < 1e-5, n
        assert np.linalg.norm(s.position[-1] - sm.position[-1]) < 1e-5, n
        assert quat.distance(s.quaternion[0], sm.quaternion[0]) < 1e-4, n
        assert quat.distance(s.quaternion[-1], sm.quaternion[-1]) < 1e-4, n
        assert s.force[0] == pytest.approx(sm.force[0], abs=0.05)


def test_pure_rotation_length_is_length_scale_times_angle():
    t = np.linspace(0, 2, 400)
    q = rotation_about([1, 0, 1], 1.2 * rest_profile(400))
    s = resample_by_length(Demonstration(t, np.zeros((400, 3)), q), 200, length_scale=0.25)
    assert s.geodesic_length == pytest.approx(1.2, rel=1e-6)
    assert s.arc_length == 0.0
    assert s.length == pytest.approx(0.25 * 1.2, rel=1e-6)
    angles = quat.distance(s.quaternion, q[0])
    np.testing.assert_allclose(angles, 1.2 * s.sigma, atol=2e-3)


def test_pauses_are_removed_and_time_jumps_across_them():
    # move 50 mm, stand still for 1 s (with sensor noise), move 50 mm more
    rate = 200.0
    t = np.arange(0.0, 4.0, 1.0 / rate)
    u = np.interp(t, [0.0, 1.5, 2.5, 4.0], [0.0, 0.5, 0.5, 1.0])
    rng = np.random.default_rng(0)
    p = np.column_stack([0.1 * u, np.zeros_like(u), np.zeros_like(u)])
    p[(t > 1.5) & (t < 2.5)] += rng.normal(0, 1e-7, (int(((t > 1.5) & (t < 2.5)).sum()), 3))
    d = Demonstration(t, p, np.tile(IDENTITY, (len(t), 1)))
    s = resample_by_length(d, 400)
    dt = np.diff(s.t)
    assert np.all(dt >= 0.0)
    # the pause is one jump of t within one sigma step (linear interpolation may split it over two intervals)
    k = int(np.argmax(dt))
    assert s.position[k, 0] == pytest.approx(0.05, abs=5e-4)
    assert dt[k - 1:k + 2].sum() == pytest.approx(1.0, abs=0.03)
    assert np.delete(dt, [k - 1, k, k + 1]).max() < 0.02  # elsewhere t advances at the motion's pace
    steps = np.linalg.norm(np.diff(s.position, axis=0), axis=1)
    np.testing.assert_allclose(steps[5:-5], 0.1 / 399, rtol=0.02)  # no pile-up of samples at the pause
    assert s.duration == pytest.approx(d.duration)
    assert s.t[0] == d.t[0]
    assert all_finite(s.sigma, s.position, s.quaternion, s.force, s.t)


def test_zero_length_path_is_refused():
    k = 50
    d = Demonstration(np.linspace(0, 1, k), np.tile([0.6, 0.0, 0.2], (k, 1)), np.tile(IDENTITY, (k, 1)))
    with pytest.raises(ValueError, match=r"position/quaternion: .*moves"):
        resample_by_length(d, 100)


def test_path_of_noise_only_is_refused_or_finite():
    # A standing robot with femtometre jitter: either refused, or finite output (never NaN).
    rng = np.random.default_rng(0)
    k = 50
    p = np.tile([0.6, 0.0, 0.2], (k, 1)) + rng.normal(0, 1e-15, (k, 3))
    d = Demonstration(np.linspace(0, 1, k), p, np.tile(IDENTITY, (k, 1)))
    try:
        s = resample_by_length(d, 100)
    except ValueError as exc:
        assert "position/quaternion" in str(exc)
    else:
        assert all_finite(s.position, s.quaternion, s.force, s.t)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        (dict(n_samples=5), "n_samples"),
        (dict(n_samples=100.5), "n_samples"),
        (dict(length_scale=0.0), "length_scale"),
        (dict(length_scale=np.nan), "length_scale"),
        (dict(length_scale=-1.0), "length_scale"),
        (dict(pause_fraction=1.0), "pause_fraction"),
        (dict(pause_fraction=-0.1), "pause_fraction"),
        (dict(pause_fraction=np.nan), "pause_fraction"),
    ],
)
def test_resample_refuses_bad_parameters(kwargs, field):
    with pytest.raises(ValueError, match=rf"^{field}: "):
        resample_by_length(simple_demo(), **kwargs)


def test_resample_does_not_depend_on_the_sampling_rate(chamfer_100, chamfer_1k):
    a = resample_by_length(smooth(chamfer_100, 0.05), 500)
    b = resample_by_length(smooth(chamfer_1k, 0.05), 500)
    assert a.length == pytest.approx(b.length, rel=0.01)
    assert a.geodesic_length == pytest.approx(b.geodesic_length, rel=0.02)
    assert np.abs(a.position - b.position).max() < 5e-4
    assert np.rad2deg(quat.distance(a.quaternion, b.quaternion).max()) < 0.5


# ---------------------------------------------------------------- synthetic ground truth ------------------------------

def test_synthetic_chamfer_is_seeded_and_reproducible_bit_for_bit():
    from geodmp_drake import synthetic

    a = synthetic.chamfer_demonstration(100.0, seed=3)
    b = synthetic.chamfer_demonstration(100.0, seed=3)
    c = synthetic.chamfer_demonstration(100.0, seed=4)
    for name in ("t", "position", "quaternion", "force"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    assert not np.array_equal(a.position, c.position)


def test_synthetic_chamfer_is_the_same_motion_at_both_rates(chamfer_100, chamfer_1k):
    from geodmp_drake import synthetic

    clean = {r: synthetic.chamfer_demonstration(r, position_noise=0.0, orientation_noise_deg=0.0, force_noise=0.0)
             for r in (100.0, 1000.0)}
    p = np.column_stack([np.interp(clean[100.0].t, clean[1000.0].t, clean[1000.0].position[:, i]) for i in range(3)])
    np.testing.assert_allclose(p, clean[100.0].position, atol=2e-5)  # interpolation of a 20 mm/s motion at 1 ms
    assert chamfer_100.duration == pytest.approx(chamfer_1k.duration, abs=0.011)
    # the tool axis is 45 deg below horizontal everywhere (up to the 3 deg wobble and noise)
    z_axis = np.array([quat.multiply(quat.multiply(q, [0, 0, 0, 1.0]), quat.conjugate(q))[1:]
                       for q in clean[100.0].quaternion[::50]])
    tilt = np.rad2deg(np.arcsin(-z_axis[:, 2]))
    assert np.all(np.abs(tilt - 45.0) <= 3.0 + 1e-6)
    # a 1 s pause at the start of the half circle
    moving = np.linalg.norm(np.diff(clean[1000.0].position, axis=0), axis=1) > 0.0
    t_mid = clean[1000.0].t[1:][~moving]
    assert np.sum((t_mid > 2.0) & (t_mid < 15.0)) * 1e-3 == pytest.approx(1.0, abs=0.01)


@pytest.mark.parametrize("kwargs, field", [(dict(rate=0.0), "rate"), (dict(rate=np.nan), "rate"),
                                           (dict(feed_speed=-1.0), "feed_speed"),
                                           (dict(feed_speed=np.inf), "feed_speed")])
def test_synthetic_chamfer_refuses_bad_parameters(kwargs, field):
    from geodmp_drake import synthetic

    with pytest.raises(ValueError, match=rf"^{field}: "):
        synthetic.chamfer_demonstration(**kwargs)
