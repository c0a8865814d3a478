"""The ceiling's summary on outcomes with a known answer."""
import numpy as np

from cassl.report.ceiling import markdown, per_object_choice, summarize, vectors
from cassl_learner.controls import BINS


def test_vectors_start_with_the_constant_and_do_not_repeat():
    vs = vectors((9, 4, 5, 2, 0, 12), 12)
    assert vs[0] == (9, 4, 5, 2, 0, 12) and len(set(vs)) == 12
    assert all(0 <= b < n for v in vs for b, n in zip(v, BINS))


def test_per_object_choice_takes_the_best_vector_of_the_other_placements():
    # object a: vector 1 works on all three placements, the constant on one; object b: only the constant works,
    # on two of its three; per placement, the best vector elsewhere is vector 1 on a and the constant on b.
    outcomes = np.array([[1, 0, 0, 1, 1, 0],
                         [1, 1, 1, 0, 0, 0]])
    objects = ["a", "a", "a", "b", "b", "b"]
    assert per_object_choice(outcomes, objects).tolist() == [1, 1, 1, 1, 1, 0]
    s = summarize([(0,) * 6, (1,) * 6], outcomes, objects)
    assert s["constant"]["successes"] == 3 and s["per_object_choice"]["successes"] == 5
    assert s["per_placement_best"]["successes"] == 5 and s["placements_no_vector_works"] == 1
    assert s["best_single_vector"]["vector"] == [0] * 6  # 3 and 3: the first on ties
    assert s["per_object_vs_constant"]["a_only"] == 2 and s["per_object_vs_constant"]["b_only"] == 0
    assert "per object, its best vector" in markdown({"profile": "ablation", **s})


def test_a_choice_made_on_other_placements_can_fail_and_ties_go_to_the_constant():
    assert per_object_choice(np.array([[0, 1], [1, 0]]), ["a", "a"]).tolist() == [0, 0]
    assert per_object_choice(np.array([[0, 0, 1], [0, 1, 0]]), ["a"] * 3).tolist() == [0, 0, 0]
