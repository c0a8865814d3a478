import numpy as np
import pytest
import torch

from cassl_learner.inference import infer
from cassl_learner.network import NetworkConfig, PolicyNet
from cassl_learner.patches import extract_patch, patch_side, sample_centres


def test_patch_geometry():
    image = np.zeros((100, 120, 3), dtype=np.uint8)
    image[40:60, 50:70] = 255  # a white 20 px square centred at (60, 50)
    patch = extract_patch(image, (60, 50), 20, 20)
    assert patch.shape == (20, 20, 3) and patch.min() == 255
    np.testing.assert_array_equal(extract_patch(image, (61, 50), 20, 20)[:, -1], 0)  # one pixel right
    edge = extract_patch(image, (0, 0), 40, 32)  # beyond the image: border replicated, no error
    assert edge.shape == (32, 32, 3) and edge.max() == 0
    assert patch_side((10, 10, 30, 50), 1.5) == 75
    with pytest.raises(ValueError, match="no area"):
        patch_side((0, 0, 0, 5), 1.0)
    with pytest.raises(ValueError, match="HxWx3 uint8"):
        extract_patch(np.zeros((10, 10)), (5, 5), 4, 4)


def test_centres_inside_the_box():
    c = sample_centres((30, 40, 50, 20), 1000, np.random.default_rng(0))
    assert c[:, 0].min() >= 30 and c[:, 0].max() < 80 and c[:, 1].min() >= 40 and c[:, 1].max() < 60


def test_infer_picks_the_best_scored_patch():
    torch.manual_seed(0)
    model = PolicyNet(NetworkConfig("compact", 32))
    image = np.random.default_rng(0).integers(0, 255, (120, 160, 3), dtype=np.uint8)
    box = (40, 30, 60, 50)
    result = infer(model, image, box, np.random.default_rng(1))
    assert result.centres.shape == (150, 2) and [p.shape[0] for p in result.probs] == [150] * 6
    score = np.mean([p.max(axis=1) for p in result.probs], axis=0)
    assert result.best == int(np.argmax(score))
    assert result.centre == tuple(result.centres[result.best])
    np.testing.assert_array_equal(result.greedy().bins, [int(np.argmax(p)) for p in result.patch_probs])
    again = infer(model, image, box, np.random.default_rng(1), n_patches=150)
    np.testing.assert_array_equal(again.centres, result.centres)
    assert len(infer(model, image, box, np.random.default_rng(1), n_patches=7).centres) == 7
