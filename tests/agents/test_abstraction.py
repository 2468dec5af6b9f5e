"""The abstraction layer: orders, their translation into actions, building positions."""

import pytest

from agents.abstraction import AbstractionLayerAI, Attack, Build, Frame, Harvest, MoveTo, Train, java_cell
from beclone.engine.actions import attack, harvest, move, produce, return_, wait
from beclone.engine.view import View
from tests.engine.pictures import game


class Scripted(AbstractionLayerAI):
    """Gives the orders a test hands it, once."""

    def __init__(self, orders=None):
        super().__init__()
        self.todo = orders or (lambda bot, fr: None)

    def decide(self, fr):
        self.todo(self, fr)


def _bot(gs, player, orders):
    view = View(gs, player)
    bot = Scripted(orders)
    bot.reset(player, view)
    return bot, view


def test_idle_units_without_orders_wait_ten_and_busy_units_get_nothing():
    gs = game(
        """
        W0 .  .
        .  W0 .
        .  .  W1
        """
    )
    gs.issue(0, [(1, move(1))])  # unit 1 is busy now
    bot, view = _bot(gs, 0, None)
    assert bot.act(view) == [(0, wait(10))]


def test_move_harvest_return_attack_orders():
    gs = game(
        """
        $9  .   .   .
        .   W0  .   B0
        .   .   W0c1 .
        .   .   .   W1
        """
    )
    units = {u.id: u for u in gs.units}  # 0 pile, 1 worker, 2 base, 3 carrying worker, 4 enemy

    def orders(bot, fr):
        bot.harvest(units[1], units[0], units[2])
        bot.harvest(units[3], None, units[2])

    bot, view = _bot(gs, 0, orders)
    # worker 1 is not next to the pile yet: A* steps left first; worker 3 heads for the cell below the
    # base (right and up tie on f; the newer, right, is popped first); the idle base waits
    assert bot.act(view) == [(1, move(3)), (3, move(1)), (2, wait(10))]
    gs2 = game(
        """
        $9  W0  B0
        .   W0c1 .
        W1  .   .
        """
    )
    u = {x.id: x for x in gs2.units}

    def orders2(bot, fr):
        bot.harvest(u[1], u[0], u[2])
        bot.harvest(u[3], None, u[2])
        bot.attack(u[3], u[4])  # replaces unit 3's order in place

    bot, view = _bot(gs2, 0, orders2)
    # worker 3's attack replaced its harvest in place; the enemy at (0,2) is diagonal, so it steps left
    assert bot.act(view) == [(1, harvest(3)), (3, move(3)), (2, wait(10))]
    assert isinstance(bot.orders[3], Attack) and list(bot.orders) == [1, 3]
    gs3 = game(
        """
        W0c1 B0
        W1   .
        """
    )
    v = {x.id: x for x in gs3.units}
    bot, view = _bot(gs3, 0, lambda b, fr: (b.harvest(v[0], None, v[1]),))
    assert bot.act(view) == [(0, return_(1)), (1, wait(10))]
    bot, view = _bot(gs3, 0, lambda b, fr: (b.attack(v[0], v[2]),))
    assert bot.act(view) == [(0, attack(0, 1)), (1, wait(10))]


def test_completed_and_dead_orders_are_dropped_and_readded_at_the_end():
    gs = game(
        """
        W0 .  .
        W0 .  W1
        """
    )
    a, b = gs.units[0], gs.units[1]
    bot, view = _bot(gs, 0, None)
    bot.move(a, 0, 0)  # already there: completed
    bot.move(b, 1, 1)
    bot.act(view)
    assert list(bot.orders) == [1]
    bot.move(a, 2, 0)
    bot.move(b, 2, 0)  # replacing keeps unit 1 first
    assert list(bot.orders) == [1, 0]
    assert isinstance(bot.orders[1], MoveTo) and bot.orders[1].x == 2


def test_train_picks_the_best_free_side_with_up_first_on_ties():
    gs = game(
        """
        .  .  .  .  .
        .  .  B0 .  .
        .  .  .  .  $5
        W1 .  .  .  .
        """
    )
    base = gs.units[0]
    utt = gs.utt
    bot, view = _bot(gs, 0, lambda b, fr: b.train(base, utt["Worker"]))
    assert bot.act(view) == [(0, produce(1, "Worker"))]  # right is nearest to the pile
    assert bot.orders[0].done  # one shot: done once executed, dropped on the next call
    bot.todo = lambda b, fr: None
    assert bot.act(view) == [(0, wait(10))] and not bot.orders
    fr = Frame(view, bot._search)
    t = Train(base, utt["Light"])
    # Light: score by the nearest enemy (W1 at (0,3)); left (1,1) and down (2,2) are both 3 away: down comes first
    assert t.execute(fr) == produce(2, "Light")


def test_two_wanted_actions_on_one_cell_or_too_little_money_only_first_is_taken():
    gs = game(
        """
        B0 .  B0
        .  .  .
        """,
        res=(1, 5),
    )
    b1, b2 = gs.units[0], gs.units[1]
    w = gs.utt["Worker"]
    bot, view = _bot(gs, 0, lambda b, fr: (b.train(b1, w), b.train(b2, w)))
    out = bot.act(view)
    # both want the free cell between them; only the first gets it, the other waits
    assert out == [(0, produce(1, "Worker")), (1, wait(10))]


def test_find_building_position_scans_rings_top_right_bottom_left():
    gs = game(
        """
        .  .  .  .  .
        .  W0 .  .  .
        .  .  W0 .  .
        .  .  .  .  .
        .  .  .  .  .
        """
    )
    bot, view = _bot(gs, 0, None)
    fr = Frame(view, bot._search)
    w = gs.width
    # ring 1 around (2,2): top row starts at (1,1), which is taken, so (2,1)
    assert bot.find_building_position(fr, [], 2, 2) == 2 + 1 * w
    assert bot.find_building_position(fr, [2 + 1 * w], 2, 2) == 3 + 1 * w
    # around (0,0): no top row, so the right column (1,0) first
    assert bot.find_building_position(fr, [], 0, 0) == 1
    # a full ring moves on to the next one
    taken = [x + y * w for y in (1, 2, 3) for x in (1, 2, 3)]
    assert bot.find_building_position(fr, taken, 2, 2) == 0


def test_build_walks_next_to_the_cell_then_produces():
    gs = game(
        """
        W0 .  .  .
        .  .  .  .
        .  .  .  W1
        """,
        res=(10, 0),
    )
    worker = gs.units[0]
    bot, view = _bot(gs, 0, lambda b, fr: b.build(worker, gs.utt["Base"], 2, 0))
    assert bot.act(view) == [(0, move(1))]
    gs.issue(0, [(0, move(1))])
    while gs.pending:
        gs.cycle()
    bot.todo = lambda b, fr: None
    assert bot.act(view) == [(0, produce(1, "Base"))]
    assert isinstance(bot.orders[0], Build)


def test_harvest_completes_when_its_target_is_gone():
    gs = game(
        """
        $1 W0 B0
        """
    )
    pile, worker, base = gs.units
    bot, view = _bot(gs, 0, lambda b, fr: b.harvest(worker, pile, base))
    assert bot.act(view) == [(1, harvest(3)), (2, wait(10))]
    gs.issue(0, [(1, harvest(3))])
    while gs.pending:
        gs.cycle()
    assert not pile.alive and worker.resources == 1
    bot.todo = lambda b, fr: None
    # carrying now: the order still holds (its base exists) and brings the load home
    assert bot.act(view) == [(1, return_(1)), (2, wait(10))]
    assert isinstance(bot.orders[1], Harvest)


def test_java_cell_truncates_like_java():
    assert java_cell(-1, 8) == (-1, 0)
    assert java_cell(17, 8) == (1, 2)


@pytest.mark.parametrize(
    "game_map, a, b",
    [
        ("16x16/basesWorkers16x16.xml", "LightRush", "LightDefense"),
        ("8x8/basesWorkers8x8.xml", "WorkerRush", "WorkerRush"),
    ],
)
def test_the_step_memo_answers_as_the_search_does(monkeypatch, game_map, a, b):
    from agents.abstraction import StepMemo
    from beclone.match import play_match
    from beclone.policy import make_policy

    with_memo = play_match(game_map, make_policy(a), make_policy(b), max_cycles=800)
    memos = []
    useful = StepMemo.useful
    monkeypatch.setattr(StepMemo, "useful", lambda self: memos.append(self) or useful(self))
    assert play_match(game_map, make_policy(a), make_policy(b), max_cycles=800).digest == with_memo.digest
    assert any(m.hits for m in memos)  # the memo did answer searches
    monkeypatch.setattr(StepMemo, "useful", lambda self: False)
    assert play_match(game_map, make_policy(a), make_policy(b), max_cycles=800).digest == with_memo.digest
