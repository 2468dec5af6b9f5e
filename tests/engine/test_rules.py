"""Scenario tests: one rule of microRTS per test, on tiny boards drawn as ASCII pictures.

Each test follows a rule of the rules reference (sections 2 and 7) and checks
the state after the cycles that matter. Pictures are read by
``tests/engine/pictures.py``: ``W0`` is a worker of player 0, ``$20`` a pile of
20, ``#`` a wall; units get IDs in reading order.
"""

import dataclasses
import random

import pytest

from beclone.engine.actions import DOWN, LEFT, RIGHT, UP, attack, harvest, move, produce, return_, wait
from beclone.engine.game import GameState
from beclone.engine.maps import load_map
from beclone.engine.units import UnitTypeTable, unit_type_table
from beclone.engine.view import View
from beclone.match import play_match
from tests.engine.pictures import at, game, pending, run, run_to


def _variant(version: int = 2, **changes: dict) -> UnitTypeTable:
    """A unit-type table with some fields changed, e.g. ``Worker={"attack_time": 25}``."""
    base = unit_type_table(version)
    types = tuple(dataclasses.replace(t, **changes.get(t.name, {})) for t in base.types)
    return UnitTypeTable(version=version, types=types)


# --------------------------------------------------------------- timing
def test_effect_lands_at_the_end_of_the_duration_and_the_clock_ticks_first():
    gs = game(". W0 B1")
    gs.issue(0, [(0, move(LEFT))])
    assert pending(gs, 0) == "move(left)@0"
    run(gs, 9)
    assert gs.time == 9 and at(gs, 1, 0) == "W0" and not gs.is_idle(gs.unit(0))
    gs.cycle()  # the clock moves to 10, then the move takes effect
    assert gs.time == 10 and at(gs, 0, 0) == "W0" and at(gs, 1, 0) == "."
    assert gs.is_idle(gs.unit(0))


def test_harvest_and_return_loop_of_the_reference_example():
    gs = game(
        """
        $20 .  .
        .   W0 B0
        """
    )
    worker, pile = gs.unit(1), gs.unit(0)
    gs.issue(0, [(1, move(LEFT))])
    run_to(gs, 10)
    assert (worker.x, worker.y) == (0, 1)
    gs.issue(0, [(1, harvest(UP))])
    run_to(gs, 29)
    assert pile.resources == 20 and worker.resources == 0
    gs.cycle()
    assert gs.time == 30 and pile.resources == 19 and worker.resources == 1
    gs.issue(0, [(1, move(RIGHT))])
    run_to(gs, 40)
    gs.issue(0, [(1, return_(RIGHT))])
    run_to(gs, 49)
    assert gs.res[0] == 5
    gs.cycle()
    assert gs.time == 50 and gs.res[0] == 6 and worker.resources == 0


def test_return_lasts_move_time_not_return_time():
    utt = _variant(Worker={"move_time": 7, "return_time": 13})
    gs = game("W0c1 B0 B1", utt=utt)
    gs.issue(0, [(0, return_(RIGHT))])
    assert gs.pending[0].finish == 7
    run(gs, 6)
    assert gs.res[0] == 5
    gs.cycle()
    assert gs.time == 7 and gs.res[0] == 6 and gs.unit(0).resources == 0


def test_actions_finishing_together_run_in_issue_order_across_players():
    # one unit left in the pile: whoever was issued first takes it
    gs = game("W0 $1 W1 B0 B1")
    gs.issue(1, [(2, harvest(LEFT))])
    gs.issue(0, [(0, harvest(RIGHT))])
    run(gs, 20)
    assert gs.unit(2).resources == 1 and gs.unit(0).resources == 0
    assert gs.unit(1) is None  # the pile is gone


def test_actions_finishing_together_run_in_list_order_within_a_player():
    gs = game("W0 $1 W0 B1")
    gs.issue(0, [(2, harvest(LEFT)), (0, harvest(RIGHT))])
    run(gs, 20)
    assert gs.unit(2).resources == 1 and gs.unit(0).resources == 0


# ----------------------------------------------------------- production
def test_produce_cost_is_reserved_then_deducted_and_the_unit_appended_with_the_next_id():
    gs = game("B0 . W1", res=(2, 0))
    gs.issue(0, [(0, produce(RIGHT, "Worker"))])
    assert gs.reserved_money(0) == 1 and gs.res[0] == 2
    assert not gs.free(1, 0)
    run(gs, 49)
    assert gs.res[0] == 2 and at(gs, 1, 0) == "."
    gs.cycle()
    assert gs.time == 50 and gs.res[0] == 1 and gs.reserved_money(0) == 0
    new = gs.units[-1]
    assert (new.id, new.type.name, new.player, new.x, new.y, new.hp) == (2, "Worker", 0, 1, 0, 1)
    assert gs.stats[0].produced == 1 and gs.stats[0].produced_by_type == {"Worker": 1}


def test_a_production_that_fails_for_lack_of_money_still_consumes_an_id():
    # money 2, three produces of cost 1 pass the pairwise check; the third finds no money
    gs = game(
        """
        B0 . B0 . B0
        .  . .  . .
        W1 . .  W0c1 B0
        """,
        res=(2, 0),
    )
    ids = {(u.x, u.y): u.id for u in gs.units}
    bases = [ids[(0, 0)], ids[(2, 0)], ids[(4, 0)]]
    rep = gs.issue(0, [(b, produce(DOWN, "Worker")) for b in bases])
    assert rep.cancelled == 0 and gs.reserved_money(0) == 3
    run_to(gs, 50)
    assert gs.res[0] == 0
    assert [at(gs, x, 1) for x in (0, 2, 4)] == ["W0", "W0", "."]
    made = [u.id for u in gs.units if u.y == 1]
    assert made == [6, 7] and gs.next_id == 9  # ID 8 went to the failed production
    gs.issue(0, [(ids[(3, 2)], return_(RIGHT))])
    run_to(gs, 60)
    assert gs.res[0] == 1
    gs.issue(0, [(bases[2], produce(DOWN, "Worker"))])
    run_to(gs, 110)
    assert gs.units[-1].id == 9 and at(gs, 4, 1) == "W0"


# ------------------------------------------------------- illegal orders
@pytest.mark.parametrize(
    ("picture", "res", "uid", "action", "expected"),
    [
        ("W0 . B1", (5, 5), 0, move(LEFT), "wait(10)"),  # off the map
        ("$5 W0c1 B1", (5, 5), 1, harvest(LEFT), "wait(20)"),  # harvest while carrying
        ("W0 . B1", (4, 5), 0, produce(RIGHT, "Barracks"), "wait(100)"),  # barracks without money
        ("W0 # B1", (5, 5), 0, move(RIGHT), "wait(10)"),  # into a wall
        ("W0 W0 B1", (5, 5), 0, move(RIGHT), "wait(10)"),  # into a unit
        ("W0 . B1", (5, 5), 0, attack(1, 0), "wait(5)"),  # attack on an empty cell
        ("W0 . B1", (5, 5), 0, attack(2, 0), "wait(5)"),  # out of range
        ("W0 . B1", (5, 5), 0, produce(RIGHT, "Light"), "wait(80)"),  # a worker cannot make lights
        ("W0 B1 .", (5, 5), 0, return_(RIGHT), "wait(10)"),  # nothing carried, foreign base
    ],
)
def test_an_illegal_action_becomes_a_wait_of_its_own_duration(picture, res, uid, action, expected):
    gs = game(picture, res=res)
    rep = gs.issue(0, [(uid, action)])
    assert rep.illegal == 1 and gs.stats[0].illegal == 1
    assert pending(gs, uid) == f"{expected}@0"


def test_orders_for_missing_and_foreign_units_are_ignored_and_counted():
    gs = game("W0 . W1")
    rep = gs.issue(0, [(1, move(LEFT)), (99, wait(1))])
    assert (rep.foreign_unit, rep.unknown_unit, rep.issued) == (1, 1, 0)
    assert pending(gs, 1) is None
    assert gs.stats[0].invalid == 2


# ------------------------------------------- a unit that already has an action
def test_a_second_action_in_one_player_action_replaces_the_first():
    gs = game(
        """
        W0 . B1
        .  . .
        """
    )
    rep = gs.issue(0, [(0, move(RIGHT)), (0, move(DOWN))])
    assert (rep.issued, rep.duplicate, rep.replaced, rep.invalid) == (2, 1, 0, 0)
    assert pending(gs, 0) == "move(down)@0"
    assert gs.free(1, 0) and not gs.free(0, 1)  # the first move's cell is no longer reserved
    assert gs.idle_count(0) == 0
    run(gs, 10)
    assert at(gs, 0, 1) == "W0" and at(gs, 1, 0) == "." and gs.is_idle(gs.unit(0))
    assert gs.next_completion() is None  # the first move left no completion behind


def test_the_second_action_is_checked_against_the_first_and_a_clash_cancels_both():
    gs = game("B0 . W1", res=(1, 0))
    rep = gs.issue(0, [(0, produce(RIGHT, "Worker")), (0, produce(DOWN, "Worker"))])
    # DOWN is off the board: illegal, so a wait of its duration; no clash with the first
    assert pending(gs, 0) == "wait(50)@0" and rep.illegal == 1 and gs.reserved_money(0) == 0
    gs = game(
        """
        B0 .
        .  W1
        """,
        res=(1, 0),
    )
    rep = gs.issue(0, [(0, produce(RIGHT, "Worker")), (0, produce(DOWN, "Worker"))])
    # 1 + 1 exceeds the money: the pending first produce and the second cancel each other
    assert rep.cancelled == 2 and rep.duplicate == 1
    assert pending(gs, 0) == "wait(50)@0" and gs.reserved_money(0) == 0 and gs.free(1, 0)


def test_a_clash_of_the_replaced_action_with_another_unit_stays():
    gs = game(
        """
        W0 . W0
        .  . .
        """
    )
    gs.issue(0, [(0, move(RIGHT)), (1, move(LEFT)), (0, move(DOWN))])
    # unit 0's first move and unit 1's move cancelled each other; unit 0's second move replaced its wait
    assert pending(gs, 1) == "wait(10)@0" and pending(gs, 0) == "move(down)@0"
    run(gs, 10)
    assert at(gs, 0, 1) == "W0" and at(gs, 2, 0) == "W0"


def test_an_action_for_a_busy_unit_replaces_its_pending_action():
    gs = game(
        """
        W0 . B1
        .  . .
        """
    )
    gs.issue(0, [(0, move(RIGHT))])
    run(gs, 3)
    rep = gs.issue(0, [(0, move(DOWN))])
    assert (rep.issued, rep.replaced, rep.duplicate, rep.invalid) == (1, 1, 0, 0)
    assert gs.stats[0].replaced == 1
    assert pending(gs, 0) == "move(down)@3" and gs.free(1, 0)
    run_to(gs, 10)
    assert at(gs, 0, 0) == "W0" and not gs.is_idle(gs.unit(0))  # the first move never lands
    run_to(gs, 13)
    assert at(gs, 0, 1) == "W0" and gs.is_idle(gs.unit(0))


def test_a_busy_unit_reissued_into_its_own_reservation_is_cancelled_and_stops():
    gs = game("W0 . B1")
    gs.issue(0, [(0, move(RIGHT))])
    run(gs, 3)
    rep = gs.issue(0, [(0, move(RIGHT))])  # clashes with its own move of an earlier cycle
    assert rep.cancelled == 1 and rep.replaced == 1
    assert pending(gs, 0) == "wait(-1)@3" and gs.free(1, 0)
    gs.cycle()
    assert gs.is_idle(gs.unit(0)) and at(gs, 0, 0) == "W0"
    run_to(gs, 12)
    assert at(gs, 0, 0) == "W0"


def test_a_replacing_action_keeps_the_old_ones_place_in_issue_order():
    gs = game("W1 W0 W0 W1")
    gs.events = []
    gs.issue(0, [(1, attack(0, 0)), (2, attack(3, 0)), (1, attack(0, 0))])
    run(gs, 5)
    attacks = [e[2] for e in gs.events if e[0] == "attack"]
    assert attacks == [1, 2]  # unit 1's second attack runs in the first one's place


def test_busy_units_refuse_ignores_and_counts_actions_for_units_with_a_pending_action():
    gs = game("W0 . B1", busy_units="refuse")
    gs.issue(0, [(0, move(RIGHT))])
    rep = gs.issue(0, [(0, wait(3))])
    assert (rep.busy_unit, rep.issued, rep.invalid) == (1, 0, 1)
    assert pending(gs, 0) == "move(right)@0" and gs.stats[0].busy_unit == 1
    gs2 = game("W0 . B1", busy_units="refuse")
    rep = gs2.issue(0, [(0, move(RIGHT)), (0, wait(3))])
    assert (rep.busy_unit, rep.issued) == (1, 1) and pending(gs2, 0) == "move(right)@0"
    assert gs2.clone().busy_units == "refuse"
    with pytest.raises(ValueError, match="busy_units"):
        game("W0", busy_units="sometimes")


def test_follow_the_leader_is_illegal_in_one_cycle():
    gs = game("W0 W0 . B1")
    rep = gs.issue(0, [(1, move(RIGHT)), (0, move(RIGHT))])
    assert rep.illegal == 1
    assert pending(gs, 1) == "move(right)@0" and pending(gs, 0) == "wait(10)@0"


# ----------------------------------------------------------- conflicts
def test_same_cycle_move_conflict_cancel_both():
    gs = game("W0 . L1")
    gs.issue(0, [(0, move(RIGHT))])
    gs.issue(1, [(1, move(LEFT))])
    assert pending(gs, 0) == "wait(8)@0" and pending(gs, 1) == "wait(8)@0"
    assert gs.free(1, 0)
    run(gs, 8)
    assert gs.is_idle(gs.unit(0)) and gs.is_idle(gs.unit(1)) and at(gs, 1, 0) == "."


def test_same_cycle_move_conflict_cancel_random_is_seeded():
    outcomes = set()
    for seed in range(20):
        results = []
        for _ in range(2):
            gs = game("W0 . L1", conflicts="cancel-random", seed=seed)
            gs.issue(0, [(0, move(RIGHT))])
            gs.issue(1, [(1, move(LEFT))])
            results.append((pending(gs, 0), pending(gs, 1)))
        assert results[0] == results[1]  # same seed, same choice
        outcomes.add(results[0])
    assert outcomes == {("move(right)@0", "wait(8)@0"), ("wait(8)@0", "move(left)@0")}


def test_same_cycle_move_conflict_alternating():
    gs = game(
        """
        W0 . L1
        .  . .
        W0 . L1
        """,
        conflicts="alternating",
    )
    gs.issue(0, [(0, move(RIGHT)), (2, move(RIGHT))])
    gs.issue(1, [(1, move(LEFT)), (3, move(LEFT))])
    # first conflict (counter 0): the new action is cancelled; second (counter 1): the old one
    assert pending(gs, 1) == "wait(8)@0" and pending(gs, 0) == "move(right)@0"
    assert pending(gs, 2) == "wait(8)@0" and pending(gs, 3) == "move(left)@0"
    run(gs, 10)
    assert at(gs, 1, 0) == "W0" and at(gs, 1, 2) == "L1"


def test_two_produces_exceeding_money_in_one_cycle_both_become_wait_50():
    gs = game("B0 . B0 W1", res=(1, 0))
    rep = gs.issue(0, [(0, produce(RIGHT, "Worker")), (1, produce(LEFT, "Worker"))])
    assert rep.cancelled == 2
    assert pending(gs, 0) == "wait(50)@0" and pending(gs, 1) == "wait(50)@0"
    assert gs.reserved_money(0) == 0


def test_same_player_conflict_in_one_player_action():
    gs = game("W0 . W0 B1")
    gs.issue(0, [(0, move(RIGHT)), (1, move(LEFT))])
    assert pending(gs, 0) == "wait(10)@0" and pending(gs, 1) == "wait(10)@0"


def test_earlier_cycle_conflict_cancels_only_the_new_action_into_wait_minus_1():
    gs = game("W0 . L1")
    gs.issue(0, [(0, move(RIGHT))])
    gs.cycle()
    rep = gs.issue(1, [(1, move(LEFT))])
    assert rep.cancelled == 1
    assert pending(gs, 1) == "wait(-1)@1" and pending(gs, 0) == "move(right)@0"
    gs.cycle()
    assert gs.time == 2 and gs.is_idle(gs.unit(1))
    run_to(gs, 10)
    assert at(gs, 1, 0) == "W0"


# ---------------------------------------------------------------- combat
def test_mutual_kill_is_a_draw():
    gs = game("W0 W1")
    gs.issue(0, [(0, attack(1, 0))])
    gs.issue(1, [(1, attack(0, 0))])
    run(gs, 4)
    assert len(gs.units) == 2
    over = gs.cycle()
    assert over and gs.units == [] and gs.winner() == -1


@pytest.mark.parametrize("attack_first", [False, True])
def test_a_base_killed_in_the_cycle_its_produce_finishes_still_produces(attack_first):
    utt = _variant(Worker={"attack_time": 50}) if attack_first else unit_type_table(2)
    gs = game("W0 B1h1 .", res=(0, 1), utt=utt)
    if attack_first:
        gs.issue(0, [(0, attack(1, 0))])
        gs.issue(1, [(1, produce(RIGHT, "Worker"))])
    else:
        gs.issue(1, [(1, produce(RIGHT, "Worker"))])
        run_to(gs, 45)
        gs.issue(0, [(0, attack(1, 0))])
    assert gs.pending[1].finish == 50 and gs.pending[0].finish == 50
    run_to(gs, 49)
    over = gs.cycle()
    assert gs.unit(1) is None  # the base died
    assert at(gs, 2, 0) == "W1" and gs.res[1] == 0  # and its worker appeared
    assert not over


def test_an_attack_hits_whoever_stands_on_the_cell_when_it_lands():
    utt = _variant(Worker={"attack_time": 25})
    gs = game(
        """
        W0 W1 .
        .  W0 .
        """,
        utt=utt,
    )
    gs.issue(0, [(0, attack(1, 0))])
    gs.issue(1, [(1, move(RIGHT))])
    run_to(gs, 10)
    assert at(gs, 1, 0) == "."
    gs.issue(0, [(2, move(UP))])  # player 0's own worker walks into the target cell
    run_to(gs, 25)
    assert gs.unit(2) is None and gs.unit(1) is not None  # friendly fire
    assert gs.stats[0].killed == 0 and gs.stats[0].lost == 1


def test_a_unit_that_moves_away_before_the_attack_lands_escapes():
    gs = game("W0 W1 . B1")
    gs.issue(1, [(1, move(RIGHT))])
    run_to(gs, 7)
    gs.issue(0, [(0, attack(1, 0))])
    run_to(gs, 12)
    assert gs.unit(1).hp == 1 and at(gs, 2, 0) == "W1"
    assert gs.stats[0].damage_dealt == 0


def test_an_attack_issued_as_the_target_starts_moving_still_hits():
    gs = game("W0 W1 . B1")
    gs.issue(0, [(0, attack(1, 0))])
    gs.issue(1, [(1, move(RIGHT))])
    run_to(gs, 5)
    assert gs.unit(1) is None and gs.stats[0].killed == 1
    run_to(gs, 10)  # the dead unit's move never happens
    assert at(gs, 2, 0) == "."


def test_units_die_at_zero_hit_points_and_damage_accumulates():
    gs = game("L0 H1h4 B0")
    for t in (0, 5):
        run_to(gs, t)
        gs.issue(0, [(0, attack(1, 0))])
    run_to(gs, 5)
    assert gs.unit(1).hp == 2
    run_to(gs, 10)
    assert gs.unit(1) is None and gs.gameover() and gs.winner() == 0


def test_ranged_attack_reaches_squared_euclidean_distance_nine_without_line_of_sight():
    gs = game(
        """
        R0 # . W1
        #  # W1 .
        .  W1 . .
        """
    )
    targets = {(a.x, a.y) for a in gs.legal_actions(gs.unit(0)) if a.type == 5}
    assert targets == {(3, 0), (2, 1), (1, 2)}  # 9, 5 and 5; walls do not block
    gs2 = game("R0 . . . W1")
    assert not [a for a in gs2.legal_actions(gs2.unit(0)) if a.type == 5]  # 16 > 9


# ------------------------------------------------------------- resources
def test_a_pile_vanishes_when_it_reaches_zero():
    gs = game("$1 W0 B0 B1")
    gs.issue(0, [(1, harvest(LEFT))])
    run_to(gs, 20)
    assert gs.unit(0) is None and at(gs, 0, 0) == "." and len(gs.units) == 3
    assert gs.unit(1).resources == 1 and gs.stats[0].harvested == 1


def test_return_to_a_base_that_died_does_nothing_and_the_load_stays():
    gs = game("W0c1 B0h1 W1")
    gs.issue(0, [(0, return_(RIGHT))])
    gs.issue(1, [(2, attack(1, 0))])
    run_to(gs, 10)
    assert gs.unit(1) is None and gs.res[0] == 5 and gs.unit(0).resources == 1


# ----------------------------------------------------- end of the game
def test_gameover_and_winner_count_only_player_units():
    gs = game("$5 W0 . B1")
    assert not gs.gameover() and gs.winner() == -1
    gs2 = game("$5 W0 . .")
    assert gs2.gameover() and gs2.winner() == 0
    gs3 = game("$5 . . .")
    assert gs3.gameover() and gs3.winner() == -1


def _passive():
    from agents.passive import PassiveAI

    return PassiveAI()


def test_the_cycle_limit_with_both_players_alive_is_a_tie():
    r = play_match("8x8/basesWorkers8x8.xml", _passive(), _passive(), max_cycles=300)
    assert (r.winner, r.cycles, r.reason) == (-1, 300, "time_limit")


def test_a_one_sided_map_ends_at_t1_with_player_0_the_winner(tmp_path):
    path = tmp_path / "oneSided4x4.xml"
    path.write_text(
        """<rts.PhysicalGameState width="4" height="4">
  <terrain>0000000000000000</terrain>
  <players><rts.Player ID="0" resources="5"/><rts.Player ID="1" resources="5"/></players>
  <units>
    <rts.units.Unit type="Resource" ID="0" player="-1" x="0" y="0" resources="20" hitpoints="1"/>
    <rts.units.Unit type="Base" ID="1" player="0" x="2" y="1" resources="0" hitpoints="10"/>
    <rts.units.Unit type="Worker" ID="2" player="0" x="1" y="1" resources="0" hitpoints="1"/>
  </units>
</rts.PhysicalGameState>"""
    )
    r = play_match(str(path), _passive(), _passive(), max_cycles=100)
    assert (r.winner, r.cycles, r.reason) == (0, 1, "elimination")


# ------------------------------------------------------------ version 3
def _v3_damages(seed: int) -> list[int]:
    gs = game("H0 B1h999 W1", utt=3, seed=seed)
    gs.events = []
    for t in range(0, 200, 5):
        run_to(gs, t)
        gs.issue(0, [(0, attack(1, 0))])
    run_to(gs, 200)
    return [e[5] for e in gs.events if e[0] == "attack"]


def test_v3_damage_is_random_in_range_and_drawn_from_the_games_seeded_generator():
    a, b, c = _v3_damages(1), _v3_damages(1), _v3_damages(2)
    assert len(a) == 40 and a == b and a != c
    assert set(a) <= set(range(0, 7)) and len(set(a)) > 3


def test_v3_base_produce_time_is_10():
    for version, present in ((3, True), (2, False)):
        gs = game("W0 . B1", res=(10, 0), utt=version)
        gs.issue(0, [(0, produce(RIGHT, "Base"))])
        run_to(gs, 10)
        assert (at(gs, 1, 0) == "B0") is present
    assert unit_type_table(3)["Base"].produce_time == 10
    assert unit_type_table(1)["Base"].produce_time == 250


# --------------------------------------------------- partial observation
def test_partial_view_uses_sight_radius_and_euclidean_distance():
    gs = game(
        """
        W0 .  .  W1 .
        .  .  .  .  W1
        .  .  $5 .  .
        .  .  .  .  .
        .  .  .  .  $9
        """
    )
    view = View(gs, 0, partial=True)
    seen = {(u.x, u.y) for u in view.units}
    # worker sight 3: (3,0) at 9 and (2,2) at 8 are seen; (4,1) at 17 and (4,4) at 32 are not
    assert seen == {(0, 0), (3, 0), (2, 2)}
    assert view.unit_at(4, 1) is None and view.unit_at(3, 0) is not None
    assert [u.resources for u in view.resource_units()] == [5]  # the far pile is removed too
    assert view.visible(2, 2) and not view.visible(4, 4)
    full = View(gs, 0)
    assert len(full.units) == len(gs.units)


def test_partial_view_hides_reservations_of_unseen_units():
    gs = game(
        """
        W0 . . . . . .
        .  . . . . W1 .
        """
    )
    gs.issue(1, [(1, move(LEFT))])
    assert not gs.free(4, 1)
    assert View(gs, 0, partial=True).free(4, 1)
    assert not View(gs, 1, partial=True).free(4, 1)


# ------------------------------------------------------ event-driven clock
def test_idle_count_and_skipping_quiet_cycles():
    gs = game("W0 . . B1")
    assert (gs.idle_count(0), gs.idle_count(1)) == (1, 1)
    gs.issue(0, [(0, move(RIGHT))])
    gs.issue(1, [(1, wait(25))])
    assert (gs.idle_count(0), gs.idle_count(1)) == (0, 0)
    assert gs.skip_quiet_cycles(100) == 9 and gs.time == 9  # stops before the move lands at t=10
    assert gs.skip_quiet_cycles(100) == 0
    gs.cycle()
    assert at(gs, 1, 0) == "W0" and gs.idle_count(0) == 1
    assert gs.skip_quiet_cycles(20) == 10 and gs.time == 20  # bounded by ``until``
    run_to(gs, 25)
    assert gs.idle_count(1) == 1


def test_a_view_counts_and_names_its_players_idle_units():
    gs = game("W0 W0 . B1")
    view = View(gs, 0)
    assert view.idle_count() == 2 and view.idle_ids() == {0, 1}
    gs.issue(0, [(0, wait(5))])
    assert view.idle_count() == 1 and view.idle_ids() == {1} == {u.id for u in view.idle_units()}
    gs.issue(0, [(1, wait(5))])
    assert view.idle_count() == 0 and view.idle_ids() == set()
    assert View(gs, 1).idle_ids() == {2}


def test_issue_for_a_player_that_does_not_exist_is_a_programming_error():
    import pytest

    from beclone.engine.maps import load_map

    gs = load_map("8x8/basesWorkers8x8.xml").new_game()
    for bad in (-1, 2):
        with pytest.raises(ValueError, match="player must be 0..1"):
            gs.issue(bad, [])


# ------------------------------------------------------- search copies
def test_a_game_copy_plays_on_without_touching_the_real_game():
    gs = game("W0 . . . . . W1")
    gs.issue(1, [(1, move(LEFT))])
    copy = View(gs, 0).game_copy()
    assert [u.id for u in copy.units] == [0, 1] and copy.assignment(copy.unit(1)).action == move(LEFT)
    copy.issue(0, [(0, move(RIGHT))])
    run(copy, 10)
    assert at(copy, 1, 0) == "W0" and at(copy, 5, 0) == "W1"
    assert gs.time == 0 and at(gs, 0, 0) == "W0" and at(gs, 6, 0) == "W1" and gs.is_idle(gs.unit(0))


def test_a_clone_draws_the_same_numbers_as_the_original_independently():
    gs = game("W0 . W1", conflicts="cancel-random", seed=3)
    first = gs.clone()
    second = first.clone()
    draws = [g.rng.random() for g in (second, gs, first)]
    assert draws[0] == draws[1] == draws[2]
    assert gs.rng.random() == first.rng.random() == second.rng.random()


def test_a_partial_game_copy_holds_only_what_the_player_sees():
    gs = game("W0 . . . . . W1 $5")
    gs.issue(1, [(1, move(LEFT))])
    copy = View(gs, 0, partial=True).game_copy()
    assert [u.id for u in copy.units] == [0]
    assert copy.free(5, 0) and not gs.free(5, 0)  # the unseen move's reservation is gone too
    assert copy.stats[1].lost == 0 and gs.stats[1].lost == 0


def _occupancy_from_board(gs) -> bytearray:
    occ = bytearray(gs.terrain)
    for u in gs.units:
        occ[u.x + u.y * gs.width] = 1
    return occ


@pytest.mark.parametrize("map_name", ["8x8/basesWorkers8x8Obstacle.xml", "8x8/FourBasesWorkers8x8.xml"])
def test_the_occupancy_is_the_walls_and_the_units_after_every_cycle(map_name):
    gs = load_map(map_name).new_game(seed=1)
    rng = random.Random(1)
    while gs.time < 800 and not gs.gameover():
        for p in (0, 1):
            gs.issue(p, [(u.id, rng.choice(gs.legal_actions(u))) for u in gs.idle_units(p)])
        gs.cycle()
        assert gs.occupancy() == _occupancy_from_board(gs) == gs.clone().occupancy()


def test_a_cell_a_unit_leaves_goes_back_to_its_terrain():
    gs = game("W0 . .")
    # a unit standing on a wall (no shipped map has one) steps off it: the wall stays closed
    odd = GameState(3, 1, b"\x01\x00\x00", [5, 5], [gs.unit(0).copy()], gs.utt)
    odd.issue(0, [(0, move(RIGHT))])
    run(odd, 10)
    assert at(odd, 1, 0) == "W0"
    assert odd.occupancy() == bytearray(b"\x01\x01\x00") == odd.clone().occupancy()
    assert move(LEFT) not in odd.legal_actions(odd.unit(0)) and not odd.is_legal(odd.unit(0), move(LEFT))
