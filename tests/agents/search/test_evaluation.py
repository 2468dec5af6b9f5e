"""microRTS's evaluation functions on hand-scored states, in the reference's single precision."""

import math

import numpy as np
import pytest

from agents.search.evaluation import (
    EVALUATIONS,
    SimpleEvaluationFunction,
    SimpleSqrtEvaluationFunction,
    SimpleSqrtEvaluationFunction2,
    SimpleSqrtEvaluationFunction3,
    evaluation_function,
    f32,
)
from tests.engine.pictures import game

# player 0: 3 money, an unhurt Base, an unhurt Worker carrying 1
# player 1: 1 money, a Light at 2 of 4 hit points, an unhurt Worker; a pile of 10 on the board
BOARD = """
B0 W0c1 .  $10
.  L1h2 W1 .
"""
# SimpleSqrt scores (20 * money + 10 * carried + 40 * cost * sqrt(hp // max_hp)):
#   player 0: 60 + 400 (Base) + 10 + 40 (Worker)            = 510
#   player 1: 20 + 0 (hurt Light counts nothing) + 40       = 60
S0, S1 = 510.0, 60.0


def test_simple_sqrt3_is_the_share_of_the_board_scaled_to_minus_one_one():
    gs = game(BOARD, res=(3, 1))
    ef = SimpleSqrtEvaluationFunction3()
    assert ef.base_score(0, gs) == S0
    assert ef.base_score(1, gs) == S1
    # Java: (2 * s1 / (s1 + s2)) - 1 in float
    java0 = float(np.float32(2) * np.float32(S0) / np.float32(S0 + S1) - np.float32(1))
    java1 = float(np.float32(2) * np.float32(S1) / np.float32(S0 + S1) - np.float32(1))
    assert ef.evaluate(0, 1, gs) == java0
    assert ef.evaluate(1, 0, gs) == java1
    assert ef.evaluate(0, 1, gs) == pytest.approx(450 / 570, rel=1e-6)
    assert ef.upper_bound(gs) == 1.0


def test_simple_sqrt3_without_units_and_without_anything():
    ef = SimpleSqrtEvaluationFunction3()
    alone = game("B0 . $5\n. . .", res=(0, 7))  # player 1 has money but no unit: scores 0
    assert ef.base_score(1, alone) == 0.0
    assert ef.evaluate(0, 1, alone) == 1.0
    assert ef.evaluate(1, 0, alone) == -1.0
    empty = game("$5 . .\n. . .", res=(4, 4))  # nobody has a unit
    assert ef.evaluate(0, 1, empty) == 0.5


def test_simple_sqrt_is_the_score_difference():
    gs = game(BOARD, res=(3, 1))
    ef = SimpleSqrtEvaluationFunction()
    assert ef.evaluate(0, 1, gs) == S0 - S1 == 450.0
    assert ef.evaluate(1, 0, gs) == -450.0
    # 40 * (free resources 10 + the richer worth: 3 money + Base 10 + Worker 1 + 1 carried = 15)
    assert ef.upper_bound(gs) == 1000.0


def test_simple_counts_hit_points_proportionally():
    gs = game(BOARD, res=(3, 1))
    ef = SimpleEvaluationFunction()
    # the Light counts 40 * 2 * 2 / 4 = 40: player 1 scores 20 + 40 + 40 = 100
    assert ef.base_score(1, gs) == 100.0
    assert ef.evaluate(0, 1, gs) == 410.0


def test_simple_sqrt2_values_hit_points_by_their_root_and_scores_victory():
    gs = game(BOARD, res=(3, 1))
    ef = SimpleSqrtEvaluationFunction2()
    s0 = 60 + 40 * (10 * math.sqrt(10) / 10) + 10 + 40  # Base, Worker
    s1 = 20 + 40 * (2 * math.sqrt(2) / 4) + 40  # Light at 2/4, Worker
    assert ef.evaluate(0, 1, gs) == pytest.approx(s0 - s1, rel=1e-6)
    assert ef.evaluate(0, 1, gs) == f32(ef.evaluate(0, 1, gs))  # a float32 value
    alone = game("B0 . $5\n. . .", res=(0, 7))
    assert ef.evaluate(0, 1, alone) == 10000.0
    assert ef.evaluate(1, 0, alone) == -10000.0


def test_names():
    assert isinstance(evaluation_function("SimpleSqrtEvaluationFunction3"), SimpleSqrtEvaluationFunction3)
    assert isinstance(evaluation_function("SimpleSqrt3"), SimpleSqrtEvaluationFunction3)
    assert isinstance(evaluation_function("SimpleSqrt"), SimpleSqrtEvaluationFunction)
    assert isinstance(evaluation_function("Simple"), SimpleEvaluationFunction)
    ef = SimpleSqrtEvaluationFunction2()
    assert evaluation_function(ef) is ef
    assert set(EVALUATIONS) == {
        "SimpleEvaluationFunction",
        "SimpleSqrtEvaluationFunction",
        "SimpleSqrtEvaluationFunction2",
        "SimpleSqrtEvaluationFunction3",
    }
    with pytest.raises(ValueError, match="Lanchester.*known: SimpleEvaluationFunction"):
        evaluation_function("Lanchester")
    with pytest.raises(ValueError, match="evaluate"):
        evaluation_function(42)
