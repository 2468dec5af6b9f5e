"""Search over copies of the game: microRTS's NaiveMCTS and MonteCarlo, and the pieces they share.

==================  ==========================================================
 module              what it holds
==================  ==========================================================
 ``forward``         the forward model: the copy a search starts from
                     (``View.game_copy()``), running a copy to the next
                     decision, playing it out with a playout policy
 ``playout``         playout policies (RandomBiased, the default; Random; any
                     policy) and their protocol
 ``evaluation``      microRTS's evaluation functions (SimpleSqrt3, the default,
                     and its siblings) and their protocol
 ``actions``         player actions: microRTS's ``PlayerActionGenerator``
                     (enumeration, random consistent actions, indices)
 ``base``            ``SearchPolicy`` (budgets, fog rule, statistics) to build
                     a search on
 ``naive_mcts``      ``NaiveMCTS`` (Ontañón 2013), registered as "NaiveMCTS"
 ``monte_carlo``     ``MonteCarlo``, registered as "MonteCarlo"
==================  ==========================================================

Nothing a search does reaches the real game: it plays on the engine's own
copies (``GameState.clone()``) with the engine's ``issue`` and ``cycle``.
"""

from agents.search.actions import PlayerAction, PlayerActionGenerator, UnitChoice, unit_choices
from agents.search.base import Budget, SearchPolicy, SearchStats
from agents.search.evaluation import (
    EvaluationFunction,
    SimpleEvaluationFunction,
    SimpleSqrtEvaluationFunction,
    SimpleSqrtEvaluationFunction2,
    SimpleSqrtEvaluationFunction3,
    evaluation_function,
)
from agents.search.forward import advance_to_decision, can_act, play_out, search_state
from agents.search.monte_carlo import MonteCarlo
from agents.search.naive_mcts import NaiveMCTS
from agents.search.playout import PlayoutPolicy, PolicyPlayout, RandomBiasedPlayout, RandomPlayout, playout_policy

__all__ = [
    "Budget",
    "EvaluationFunction",
    "MonteCarlo",
    "NaiveMCTS",
    "PlayerAction",
    "PlayerActionGenerator",
    "PlayoutPolicy",
    "PolicyPlayout",
    "RandomBiasedPlayout",
    "RandomPlayout",
    "SearchPolicy",
    "SearchStats",
    "SimpleEvaluationFunction",
    "SimpleSqrtEvaluationFunction",
    "SimpleSqrtEvaluationFunction2",
    "SimpleSqrtEvaluationFunction3",
    "UnitChoice",
    "advance_to_decision",
    "can_act",
    "evaluation_function",
    "play_out",
    "playout_policy",
    "search_state",
    "unit_choices",
]
