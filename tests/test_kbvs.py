"""KBVS (Chapter 6): rendering, the FFT magnitude, kernels and measurements, on small images."""
from __future__ import annotations

import numpy as np
import pytest

from lie_reduce.kbvs.camera import Camera, render
from lie_reduce.kbvs.experiment import read_experiment
from lie_reduce.kbvs.kernels import Kernel, sample
from lie_reduce.kbvs.measure import FourierOptions, MeasurementModel, fft_magnitude
from lie_reduce.kbvs.scene import Scene, load_scene

SMALL = Camera(height=61, width=81, focal=100.0)   # odd sizes: the centre is a pixel
RNG_TEXTURE = np.random.default_rng(7).uniform(0, 255, (200, 200)).astype(np.float32)
NATURAL = Scene(RNG_TEXTURE, texel=0.002, depth=0.6)


def pose(p=(0, 0, 0), roll=0.0):
    g = np.eye(4)
    c, s = np.cos(roll), np.sin(roll)
    g[:2, :2] = [[c, -s], [s, c]]
    g[:3, 3] = p
    return g


def test_a_translation_of_the_camera_shifts_the_image():
    # 3 px of image motion: f dx / Z = 3 -> dx = 3 Z / f; the camera right, the image left
    dx, dy = 3 * 0.6 / 100, -2 * 0.6 / 100
    goal = render(NATURAL, pose(), SMALL)
    moved = render(NATURAL, pose((dx, dy, 0)), SMALL)
    np.testing.assert_allclose(moved[2:, :-3], goal[:-2, 3:], atol=1e-2)
    assert np.abs(moved - goal).max() > 10   # and the image did change


def test_moving_to_half_the_depth_scales_the_image_by_two():
    goal = render(NATURAL, pose(), SMALL)
    near = render(NATURAL, pose((0, 0, 0.3)), SMALL)
    c2, c1 = 30, 40
    # near(w) = goal(w / 2): pixel c + 2k of the near image is pixel c + k of the goal image
    np.testing.assert_allclose(near[c2 - 30:c2 + 31:2, c1 - 40:c1 + 41:2],
                               goal[c2 - 15:c2 + 16, c1 - 20:c1 + 21], atol=1e-2)


def test_a_roll_of_the_camera_rotates_the_image():
    cam = Camera(height=41, width=41, focal=100.0)
    goal = render(NATURAL, pose(), cam)
    rolled = render(NATURAL, pose(roll=np.pi / 2), cam)
    # the camera turns +90 deg about its axis (x to y): the scene turns -90 deg in the image
    np.testing.assert_allclose(rolled, np.rot90(goal, k=1), atol=1e-2)


def test_pixel_noise_and_brightness():
    rng = np.random.default_rng(0)
    clean = render(NATURAL, pose(), SMALL)
    noisy = render(NATURAL, pose(), SMALL, noise=2.0, rng=rng)
    assert abs(np.std(noisy - clean) - 2.0) < 0.15
    np.testing.assert_allclose(render(NATURAL, pose(), SMALL, brightness=0.5), clean * 0.5,
                               rtol=1e-6)
    with pytest.raises(ValueError, match="random generator"):
        render(NATURAL, pose(), SMALL, noise=1.0)
    with pytest.raises(ValueError, match="in front of the camera"):
        render(NATURAL, pose((0, 0, 0.7)), SMALL)


def test_the_fft_magnitude_ignores_translation_of_a_segmented_scene():
    obj = np.zeros((120, 120), np.float32)
    obj[40:80, 30:95] = RNG_TEXTURE[:40, :65] * 0.5 + 60
    scene = Scene(obj, texel=0.003, depth=0.6, outside="constant")
    goal = render(scene, pose(), SMALL)
    moved = render(scene, pose((4 * 0.006, -3 * 0.006, 0)), SMALL)   # 4 px, -3 px
    F0, F1 = fft_magnitude(goal, 96), fft_magnitude(moved, 96)
    assert np.abs(moved - goal).max() > 50
    np.testing.assert_allclose(F1, F0, rtol=0, atol=1e-4 * F0.max())
    # the pruned FFT is the full one's first columns
    np.testing.assert_allclose(fft_magnitude(goal, 96, 7), F0[:, :7], rtol=1e-5, atol=1e-3)


def test_skimage_scenes_load_without_a_network():
    natural = load_scene({"image": "astronaut", "width_cm": 110})
    assert natural.texture.shape == (512, 512) and natural.outside == "mirror"
    segmented = load_scene({"image": "camera", "mask": "horse", "floor": 60})
    inside = segmented.texture[segmented.texture > 0]
    assert segmented.outside == "constant" and inside.min() >= 60 - 1e-3
    assert segmented.texture[0].max() == 0          # a black margin all round
    with pytest.raises(ValueError, match="not an image of skimage.data"):
        load_scene({"image": "no_such_image"})


@pytest.mark.parametrize("domain, expression", [
    ("image", "exp(-(w1 + 100)**2 / (2 * 70**2)) / (sqrt(2 * pi) * 70)"),
    ("image", "exp(-((w1 - 100)**2 + (w2 + 100)**2) / (2 * 70**2))"),
    ("fourier", "exp(-v1**2 / 8) + exp(-v2**2 / 8)"),
    ("fourier", "(v1**2 - v2**2) / 144 * exp(-(v1**2 + v2**2) / 288)"),
    ("fourier", "atan2(v2, v1 + 40) * sin(v1 / 7)"),
])
def test_kernel_gradients_match_finite_differences(domain, expression):
    kernel = Kernel("k", domain, expression)
    c1, c2 = np.random.default_rng(1).uniform(-150, 150, (2, 200))
    K, K1, K2 = sample(kernel, c1, c2)
    h = 1e-4
    fd1 = (sample(kernel, c1 + h, c2)[0] - sample(kernel, c1 - h, c2)[0]) / (2 * h)
    fd2 = (sample(kernel, c1, c2 + h)[0] - sample(kernel, c1, c2 - h)[0]) / (2 * h)
    scale = max(np.abs(K1).max(), np.abs(K2).max())
    np.testing.assert_allclose(K1, fd1, atol=1e-6 * scale)
    np.testing.assert_allclose(K2, fd2, atol=1e-6 * scale)


def test_kernels_are_checked_when_read():
    with pytest.raises(ValueError, match="domain must be image or fourier"):
        Kernel("k", "pixels", "w1")
    with pytest.raises(ValueError, match="unknown name"):
        Kernel("k", "image", "v1 + w1")
    with pytest.raises(ValueError, match="not finite"):
        sample(Kernel("k", "image", "1 / w1"), np.array([0.0]), np.array([0.0]))


def test_fast_measurements_equal_the_straight_ones():
    kernels = [Kernel("g", "image", "exp(-((w1 - 10)**2 + (w2 + 5)**2) / (2 * 15**2))"),
               Kernel("x", "image", "exp(-(w1 + 10)**2 / 200)"),
               Kernel("dense", "image", "sin(w1 * w2 / 37)"),
               Kernel("z", "fourier", "exp(-(v1**2 + v2**2) / 8)"),
               Kernel("c", "fourier", "(v1**2 - v2**2) * exp(-(v1**2 + v2**2) / 50)")]
    asked = {"g": ("vx", "vy", "wz"), "x": ("vx",), "dense": ("vz",), "z": ("vz", "wz"),
             "c": ("wz",)}
    model = MeasurementModel(SMALL, kernels, asked, depth=0.6,
                             fourier=FourierOptions(96, 20.0))
    image = render(NATURAL, pose((0.01, 0, 0), 0.1), SMALL)
    xi, J = model.measure(image)
    xi_ref, J_ref = model.measure_reference(image)
    np.testing.assert_allclose(xi, xi_ref, rtol=1e-4)
    np.testing.assert_allclose(J, J_ref, rtol=1e-3, atol=1e-5 * np.abs(J_ref).max())
    assert model._dense is not None and model._left is not None   # both paths exercised


def test_experiment_fields_are_checked():
    base = {"dofs": ["vx"], "kernels": {"g": {"domain": "image", "k": "w1"}},
            "kernel_sets": {"default": [{"kernels": ["g"], "dofs": ["vx"]}]}}
    read_experiment(base)
    with pytest.raises(ValueError, match="unknown field"):
        read_experiment({**base, "colour": 1})
    with pytest.raises(ValueError, match="unknown kernel"):
        read_experiment({**base, "kernel_sets": {"default": [{"kernels": ["h"],
                                                              "dofs": ["vx"]}]}})
    with pytest.raises(ValueError, match="not in kbvs.dofs"):
        read_experiment({**base, "kernel_sets": {"default": [{"kernels": ["g"],
                                                              "dofs": ["vy"]}]}})
    with pytest.raises(ValueError, match="needs a 'default' set"):
        read_experiment({**base, "kernel_sets": {}})
