import numpy as np
import pytest
import torch
from learner_synthetic import make, objects

from cassl_learner.baselines import constant_policy, modal_bins, save_constant_policy
from cassl_learner.checkpoints import load_checkpoint, train_digest
from cassl_learner.controls import BINS
from cassl_learner.inference import infer
from cassl_learner.network import NetworkConfig, PolicyNet, grasp_loss
from cassl_learner.training import TrainConfig, train_stage


def test_a_constant_policy_chooses_its_bins_for_every_image_at_a_random_patch():
    bins = [3, 9, 0, 4, 2, 17]
    model = constant_policy(NetworkConfig("compact", 32), bins)
    rng = np.random.default_rng(0)
    for seed in range(3):
        image = rng.integers(0, 255, (120, 160, 3), dtype=np.uint8)
        result = infer(model, image, (40, 30, 50, 40), np.random.default_rng(seed), n_patches=20)
        assert result.greedy().bins.tolist() == bins
        assert result.best == 0  # every patch ties: the first sampled centre, uniform in the box
    with pytest.raises(ValueError, match="one bin per control"):
        constant_policy(NetworkConfig("compact", 32), [0, 0, 0, 5, 0, 0])


def test_a_centre_patch_network_scores_the_box_centre_alone(tmp_path):
    bins = [3, 9, 0, 4, 2, 17]
    network = NetworkConfig("compact", 32, centre_patch=True)
    image = np.random.default_rng(0).integers(0, 255, (120, 160, 3), dtype=np.uint8)
    for seed in range(3):
        result = infer(constant_policy(network, bins), image, (40, 30, 51, 40), np.random.default_rng(seed))
        assert result.centres.tolist() == [[65, 50]] and result.greedy().bins.tolist() == bins
    save_constant_policy(tmp_path / "centre.pt", TrainConfig(network), bins)
    assert load_checkpoint(tmp_path / "centre.pt").model.config.centre_patch
    assert "centre_patch" not in NetworkConfig("compact", 32).to_dict()


def test_a_constant_policy_is_one_network_even_beside_an_ensembles_training(tmp_path):
    ensemble_training = TrainConfig(NetworkConfig("compact", 32), members=3)
    save_constant_policy(tmp_path / "modal.pt", ensemble_training, [3, 9, 0, 4, 2, 17])
    loaded = load_checkpoint(tmp_path / "modal.pt")
    assert isinstance(loaded.model, PolicyNet) and loaded.train.members == 1


def test_a_joint_learners_constant_is_the_paper_heads_at_its_centre(tmp_path):
    joint = TrainConfig(NetworkConfig("compact", 32, centre_patch=True, head="joint", pessimism=1.0), members=3)
    save_constant_policy(tmp_path / "centre.pt", joint, [3, 9, 0, 4, 2, 17])
    network = load_checkpoint(tmp_path / "centre.pt").model.config
    assert network.head == "marginal" and network.pessimism == 0 and network.centre_patch and network.blind


def test_modal_bins_counts_each_control():
    chosen = np.array([[1, 2, 3, 4, 0, 5], [1, 2, 3, 0, 1, 6], [2, 2, 3, 0, 1, 6]])
    assert modal_bins(chosen).tolist() == [1, 2, 3, 0, 1, 6]
    with pytest.raises(ValueError):
        modal_bins(np.zeros((0, 6)))


def test_a_blind_network_gives_one_answer_whatever_it_sees_and_learns_the_average():
    pool = objects("o", 8)
    data, _ = make(200, pool, seed=1)
    config = TrainConfig(NetworkConfig("compact", 32, blind=True), epochs=2, lr=3e-3, val_fraction=0.0)
    model, _ = train_stage(data, config)
    model.eval()
    with torch.no_grad():
        a = model(torch.from_numpy(data.images[:2]))
    assert all(torch.allclose(z[0], z[1]) for z in a)
    # theta is right on half its bins for each colour: blind, every theta bin looks alike (about 0.5 * 0.5 + ...)
    theta = torch.sigmoid(a[0][0]).numpy()
    assert theta.max() - theta.min() < 0.25


def test_masked_loss_averages_each_control_over_its_unmasked_examples():
    torch.manual_seed(0)
    logits = [torch.randn(4, n) for n in BINS]
    bins = torch.zeros(4, 6, dtype=torch.long)
    success = torch.tensor([1.0, 0.0, 1.0, 1.0])
    assert torch.isclose(grasp_loss(logits, bins, success, torch.ones(4, 6)), grasp_loss(logits, bins, success))
    mask = torch.ones(4, 6)
    mask[2:, 1] = 0.0
    full = grasp_loss(logits, bins, success, mask)
    expected = sum(torch.nn.functional.binary_cross_entropy_with_logits(z[:, 0], success) for i, z in
                   enumerate(logits) if i != 1)
    expected = expected + torch.nn.functional.binary_cross_entropy_with_logits(logits[1][:2, 0], success[:2])
    assert torch.isclose(full, expected)


def test_new_options_leave_the_digests_of_older_configs_unchanged():
    plain = TrainConfig(NetworkConfig("compact", 64), epochs=10, lr=1e-3)
    assert "rotate_theta" not in plain.to_dict() and "blind" not in plain.to_dict()["network"]
    assert train_digest(plain) != train_digest(TrainConfig(NetworkConfig("compact", 64), epochs=10, lr=1e-3,
                                                           rotate_theta=True))
    blind = TrainConfig(NetworkConfig("compact", 64, blind=True))
    assert TrainConfig.from_dict(blind.to_dict()) == blind
    assert PolicyNet(blind.network).config.blind


def test_a_fixed_patch_side_keeps_the_objects_apparent_size():
    from cassl_learner.datasets import build_dataset
    from cassl_learner.patches import patch_side

    assert patch_side((0, 0, 30, 20), 1.0) == 30 and patch_side((0, 0, 30, 20), 1.0, fixed=96) == 96
    config = NetworkConfig("compact", 32, patch_px=64)
    assert NetworkConfig.from_dict(config.to_dict()) == config and "patch_px" not in NetworkConfig().to_dict()
    with pytest.raises(ValueError, match="patch_px"):
        NetworkConfig(patch_px=-1)

    class Record:  # a bright 10 px square in a dark crop: its share of a 64 px patch, not of a 10 px one
        labelled, success, object_id, stage = True, True, "o", 0
        bins = np.zeros(6, dtype=np.int64)
        crop = np.zeros((40, 40, 3), dtype=np.uint8)
        crop[15:25, 15:25] = 255
        crop_roi, bbox, patch = (100, 100, 40, 40), (115, 115, 10, 10), (120, 120)

    relative = build_dataset([Record()], 32).images[0]
    fixed = build_dataset([Record()], 32, patch_px=64).images[0]
    assert (relative > 128).mean() > 0.9 and 0.01 < (fixed > 128).mean() < 0.05


def test_a_prior_keeps_its_vector_unless_a_bin_is_rated_that_much_higher_and_never_trains(tmp_path):
    torch.manual_seed(0)
    prior = (3, 9, 0, 4, 2, 17)
    plain = PolicyNet(NetworkConfig("compact", 32), pretrained=False).eval()
    images = torch.from_numpy(np.random.default_rng(1).integers(0, 255, (4, 32, 32, 3), dtype=np.uint8))
    logits = plain(images)
    gaps = [(z.max(1).values - z[:, b]) for z, b in zip(logits, prior)]  # how far each prior bin is behind
    for logit in (0.01, 100.0):
        model = PolicyNet(NetworkConfig("compact", 32, prior_bins=prior, prior_logit=logit), pretrained=False)
        model.load_state_dict(plain.state_dict())
        chosen = [z.argmax(1) for z in model.eval()(images)]
        for z, b, c, gap in zip(logits, prior, chosen, gaps):
            keep = gap < logit
            assert torch.equal(c[keep], torch.full_like(c[keep], b))
            assert torch.equal(c[~keep], z.argmax(1)[~keep])
        model.train()
        assert all(torch.equal(a, b) for a, b in zip(model.heads[0][-1].weight, plain.heads[0][-1].weight))
        torch.manual_seed(2)
        trained = model(images)
        torch.manual_seed(2)
        assert all(torch.equal(a, b) for a, b in zip(trained, plain.train()(images)))  # training sees no prior
        plain.eval()
    config = NetworkConfig("compact", 32, prior_bins=prior, prior_logit=1.0)
    assert NetworkConfig.from_dict(config.to_dict()) == config
    assert "prior_bins" not in NetworkConfig("compact", 32).to_dict()
    with pytest.raises(ValueError, match="a prior needs"):
        NetworkConfig("compact", 32, prior_bins=(0, 0, 0, 5, 0, 0), prior_logit=1.0)
    with pytest.raises(ValueError, match="needs prior_bins"):
        NetworkConfig("compact", 32, prior_logit=1.0)
