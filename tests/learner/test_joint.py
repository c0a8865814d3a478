"""The joint head: its search finds a known best vector, its answer is each control's slice through it, and trained
on an interaction that the marginal heads cannot represent it chooses the vector that works."""
import numpy as np
import pytest
import torch

from cassl_learner.checkpoints import load_checkpoint, save_checkpoint
from cassl_learner.controls import BINS
from cassl_learner.datasets import TrialDataset
from cassl_learner.inference import infer
from cassl_learner.joint import ENCODING, best_vectors, encode, slices
from cassl_learner.network import Ensemble, NetworkConfig, PolicyNet
from cassl_learner.training import TrainConfig, train_stage

BEST = torch.tensor([[3, 7, 1, 4, 2, 15], [12, 0, 9, 0, 1, 2]])  # one known optimum per patch


def peaked(bins: torch.Tensor) -> torch.Tensor:
    """A score (2, M) peaked at BEST[k] for patch k: minus the distance in bins, theta's two halves traded."""
    return -(bins - BEST.unsqueeze(1)).abs().float().sum(-1)


def test_search_finds_each_patchs_best_vector_and_slices_pass_through_it():
    vectors, value = best_vectors(peaked, 2)
    assert torch.equal(vectors, BEST) and torch.all(value == 0)
    through = slices(peaked, vectors)
    assert [z.shape for z in through] == [(2, n) for n in BINS]
    assert [tuple(z.argmax(1).tolist()) for z in through] == [tuple(BEST[:, i].tolist()) for i in range(6)]


def test_encoding_is_each_controls_columns():
    e = encode(torch.tensor([[0, 0, 0, 0, 2, 0], [10, 9, 9, 4, 0, 19]]))
    assert e.shape == (2, ENCODING)
    assert e[0, 8:].tolist() == [0.0, 0.0, 1.0] and e[1, 8:].tolist() == [1.0, 0.0, 0.0]
    assert e[1, 4:8].tolist() == pytest.approx([0.9, 0.9, 0.8, 0.95])  # alpha, beta, height, force bin centres


def interaction(n: int, seed: int) -> TrialDataset:
    """Uniform bins; success 0.9 when mode 0 closes with theta in the first half or mode 2 in the second, else
    0.1. Each control alone: theta's halves tie, modes 0 and 2 tie at 0.5, so greedy marginal heads get 0.5. One
    image for all (nothing in it to tell trials apart, so nothing to memorise)."""
    rng = np.random.default_rng(seed)
    bins = np.stack([rng.integers(b, size=n) for b in BINS], axis=1).astype(np.int64)
    good = ((bins[:, 4] == 0) & (bins[:, 0] < 10)) | ((bins[:, 4] == 2) & (bins[:, 0] >= 10))
    success = (rng.random(n) < np.where(good, 0.9, 0.1)).astype(np.float32)
    images = np.full((n, 32, 32, 3), 128, dtype=np.uint8)
    return TrialDataset(images, bins, success, np.array([f"o{i % 20}" for i in range(n)]), np.zeros(n, np.int64))


def test_trained_on_an_interaction_it_chooses_a_vector_that_works(tmp_path):
    config = TrainConfig(NetworkConfig("compact", 32, head="joint", centre_patch=True), epochs=6, lr=3e-3, seed=0)
    model, history = train_stage(interaction(2000, 0), config)
    assert history[-1]["val_loss"] < 0.45  # the outcome's 0.69 nats less what the interaction explains (to 0.33)
    image = np.full((40, 40, 3), 128, dtype=np.uint8)
    choice = infer(model, image, (4, 4, 32, 32), np.random.default_rng(0)).greedy().bins
    assert (choice[4] == 0 and choice[0] < 10) or (choice[4] == 2 and choice[0] >= 10)
    save_checkpoint(tmp_path / "m.pt", model, config, "d", 0, ())
    loaded = load_checkpoint(tmp_path / "m.pt", expect=config.network).model
    again = infer(loaded, image, (4, 4, 32, 32), np.random.default_rng(0)).greedy().bins
    assert np.array_equal(choice, again)


def test_an_ensemble_of_joint_networks_searches_their_mean():
    members = [PolicyNet(NetworkConfig("compact", 32, head="joint"), pretrained=False).eval() for _ in range(2)]
    images = torch.zeros(3, 32, 32, 3, dtype=torch.uint8)
    answer = Ensemble(members)(images)
    assert [z.shape for z in answer] == [(3, n) for n in BINS]
    best = {float(z.detach().max(1).values[0]) for z in answer}  # every slice passes through one best vector
    assert max(best) - min(best) < 1e-5


def test_rotation_augmentation_is_refused_with_the_joint_head():
    with pytest.raises(ValueError, match="joint head"):
        TrainConfig(NetworkConfig(head="joint"), rotate_theta=True)
    with pytest.raises(ValueError, match="unknown head"):
        NetworkConfig(head="both")


class _Said(torch.nn.Module):
    """A joint head stand-in: success `agree` for theta bin 3, `said` for theta bin 15, 0.1 elsewhere."""

    def __init__(self, said: float) -> None:
        super().__init__()
        self.said = said

    def forward(self, features: torch.Tensor, bins: torch.Tensor) -> torch.Tensor:
        p = torch.full(bins.shape[:-1], 0.1)
        p = torch.where(bins[..., 0] == 3, torch.tensor(0.7), p)
        return torch.logit(torch.where(bins[..., 0] == 15, torch.tensor(self.said), p))


@pytest.mark.parametrize("pessimism, theta", [(0.0, 15), (1.0, 3)])
def test_a_pessimistic_ensemble_gives_no_credit_where_its_members_disagree(pessimism, theta):
    config = NetworkConfig("compact", 32, head="joint", pessimism=pessimism)
    members = [PolicyNet(config, pretrained=False).eval() for _ in range(2)]
    for member, said in zip(members, (0.99, 0.5)):  # mean 0.745 at theta 15, but std 0.245; both 0.7 at theta 3
        member.joint = _Said(said)
    answer = Ensemble(members)(torch.zeros(1, 32, 32, 3, dtype=torch.uint8))
    assert int(answer[0].argmax(1)) == theta
    with pytest.raises(ValueError, match="pessimism"):
        NetworkConfig(pessimism=1.0)
