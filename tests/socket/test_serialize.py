"""microRTS's JSON and XML messages (beclone.engine.serialize): Java's bytes, and the game rebuilt from them."""

import pytest

from beclone.engine.actions import UnitAction, attack, move, parse_action, produce, wait
from beclone.engine.maps import load_map
from beclone.engine.serialize import (
    GameMirror,
    MessageError,
    actions_json,
    actions_xml,
    read_actions,
    read_state,
    read_utt,
    state_json,
    state_xml,
    utt_json,
    utt_xml,
)
from beclone.engine.trace import state_record
from beclone.engine.units import unit_type_table
from beclone.engine.view import View
from beclone.match import play_match
from beclone.policy import make_policy
from beclone.socket.transcript import read_transcript
from tests.conftest import DATA

SOCKET = DATA / "socket"
MAP8 = "8x8/basesWorkers8x8.xml"


def _entries(name: str) -> list[tuple[str, str]]:
    return read_transcript(SOCKET / f"{name}.jsonl.gz")


def _messages(name: str, command: str) -> list[str]:
    """The client's data lines that follow its ``command`` lines (e.g. the tables after ``utt``)."""
    e = _entries(name)
    return [e[i + 1][1] for i in range(len(e) - 1) if e[i][0] == "client" and e[i][1].startswith(command)]


def _client_states(name: str) -> list[str]:
    return _messages(name, "getAction")


def _server_replies(name: str) -> list[str]:
    """The server's answers to getAction."""
    e = _entries(name)
    return [e[i + 2][1] for i in range(len(e) - 2) if e[i][1].startswith("getAction")]


def _in_process_states(language: str) -> list[str]:
    """The in-process WorkerRush mirror game, written by our writer before every cycle's decisions."""
    gmap = load_map(MAP8)
    out = [(state_json if language == "json" else state_xml)(gmap.new_game())]
    write = state_json if language == "json" else state_xml

    def hook(gs):
        out.append(write(gs))

    play_match(gmap, make_policy("WorkerRush"), make_policy("WorkerRush"), on_cycle=hook)
    return out[:-1]  # the state after the last cycle is never sent


@pytest.mark.parametrize("language", ["json", "xml"])
def test_states_are_written_as_javas_socket_ai_writes_them(language):
    java = _client_states(f"{language}_beclone_WR_vs_WR_8x8")
    ours = _in_process_states(language)
    assert len(java) == len(ours) == 1365
    for t, (a, b) in enumerate(zip(java, ours)):
        assert a == b, f"t={t}"


@pytest.mark.parametrize("language", ["json", "xml"])
def test_unit_type_table_is_written_as_java_writes_it(language):
    (table, again) = _messages(f"{language}_beclone_WR_vs_WR_8x8", "utt")
    write = utt_json if language == "json" else utt_xml
    assert table == again == write(unit_type_table(2), "cancel-both")
    utt, policy = read_utt(table, language)
    assert utt is unit_type_table(2) and policy == 1


@pytest.mark.parametrize("name", ["json_java_WR_vs_WR_8x8", "xml_java_WR_vs_WR_8x8", "json_beclone_WR_vs_WR_8x8"])
def test_player_actions_read_and_write_back_to_the_same_bytes(name):
    language = name.split("_")[0]
    replies = _server_replies(name)
    assert len(replies) >= 300
    write = actions_json if language == "json" else actions_xml
    for r in replies:
        assert write(read_actions(r, language, unit_type_table(2))) == r


@pytest.mark.parametrize("name", ["json_java_WR_vs_WR_8x8", "xml_java_WR_vs_WR_8x8"])
def test_java_states_read_into_the_mirror_write_back_to_the_same_bytes(name):
    language = name.split("_")[0]
    write = state_json if language == "json" else state_xml
    mirror = GameMirror(unit_type_table(2))
    for i, text in enumerate(_client_states(name)):
        new_game = mirror.update(read_state(text, language, unit_type_table(2)))
        assert new_game == (i == 0)
        assert write(mirror.gs) == text


def test_actions_forms():
    acts = [(6, produce(0, "Worker")), (8, move(3)), (9, attack(3, 4)), (10, wait(10)), (11, UnitAction(0, -1))]
    text = actions_json(acts)
    assert text == (
        '[{"unitID":6, "unitAction":{"type":4, "parameter":0, "unitType":"Worker"}} ,'
        '{"unitID":8, "unitAction":{"type":1, "parameter":3}} ,{"unitID":9, "unitAction":{"type":5, "x":3,"y":4}} ,'
        '{"unitID":10, "unitAction":{"type":0, "parameter":10}} ,{"unitID":11, "unitAction":{"type":0}}]'
    )
    assert read_actions(text) == acts
    assert read_actions(actions_xml(acts), "xml") == acts
    assert actions_xml([(9, attack(3, 4))]) == (
        '<PlayerAction>   <action unitID="9">     <UnitAction type="5" x="3" y="4">     </UnitAction>   </action> </PlayerAction> '
    )
    # fields microRTS leaves out get its defaults; extra fields are ignored, as microRTS ignores them
    assert read_actions('[{"unitID":3, "unitAction":{"type":1, "parameter":2, "x":7}}]') == [(3, move(2))]
    assert read_actions("[]") == [] and read_actions("<PlayerAction> </PlayerAction>", "xml") == []


@pytest.mark.parametrize(
    ("text", "language", "fragment"),
    [
        ("{not json", "json", "not JSON"),
        ('{"unitID":1}', "json", "expected a JSON array"),
        ('[{"unitAction":{"type":1}}]', "json", "missing field 'unitID'"),
        ('[{"unitID":"8", "unitAction":{"type":1}}]', "json", "'unitID' must be an integer"),
        ('[{"unitID":8, "unitAction":{"type":9}}]', "json", "type must be an action type 0..5"),
        ('[{"unitID":8, "unitAction":{"type":4, "parameter":0}}]', "json", "needs unitType"),
        ('[{"unitID":8, "unitAction":{"type":4, "parameter":0, "unitType":"Dragon"}}]', "json", "unitType must be one"),
        ('[{"unitID":8}]', "json", "unitAction: expected an action object"),
        ("<PlayerAction><action><UnitAction type='1'/></action></PlayerAction>", "xml", "missing attribute 'unitID'"),
        ("<PlayerAction><action unitID='x'/></PlayerAction>", "xml", "must be an integer"),
        ("<Other/>", "xml", "expected a <PlayerAction> element"),
        ("<PlayerAction>", "xml", "not XML"),
    ],
)
def test_bad_player_actions_name_the_field(text, language, fragment):
    with pytest.raises(MessageError, match="player action message") as e:
        read_actions(text, language, unit_type_table(2))
    assert fragment in str(e.value)


def _state(units='{"type":"Worker", "ID":1, "player":0, "x":1, "y":1}', actions="", constants=True, time=5):
    pgs = '"width":3,"height":2,"terrain":"000000",' if constants else ""
    return (
        f'{{"time":{time},"pgs":{{{pgs}"players":[{{"ID":0, "resources":5}},{{"ID":1, "resources":3}}],'
        f'"units":[{units}]}},"actions":[{actions}]}}'
    )


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("[1]", "expected a JSON object"),
        ('{"time":0}', "missing field 'pgs'"),
        (_state().replace('"000000"', '"0000"'), "has 4 cells, expected width*height = 6"),
        (_state().replace('"ID":1, "resources":3', '"ID":3, "resources":3'), "ID must be 1"),
        (_state('{"type":"Dragon", "ID":1, "player":0, "x":1, "y":1}'), "type must be one of Resource"),
        (_state('{"ID":1, "player":0, "x":1, "y":1}'), "units[0]: missing field 'type'"),
        (_state('{"type":"Worker", "ID":1, "player":0, "x":1.5, "y":1}'), "'x' must be an integer"),
        (_state(actions='{"ID":1, "time":2, "action":{"type":1, "parameter":1}'), "not JSON"),
        (_state(actions='{"ID":1, "time":2}'), "actions[0].action: expected an action object"),
    ],
)
def test_bad_states_name_the_field(text, fragment):
    with pytest.raises(MessageError, match="state message") as e:
        read_state(text, "json", unit_type_table(2))
    assert fragment in str(e.value)


@pytest.mark.parametrize(
    ("units", "actions", "fragment"),
    [
        ('{"type":"Worker", "ID":1, "player":0, "x":3, "y":1}', "", "position (3,1) is off the 3x2 map"),
        ('{"type":"Worker", "ID":1, "player":2, "x":1, "y":1}', "", "player must be -1 or a player ID 0..1"),
        (
            '{"type":"Worker", "ID":1, "player":0, "x":1, "y":1},{"type":"Worker", "ID":2, "player":1, "x":1, "y":1}',
            "",
            "cell (1,1) already holds unit ID 1",
        ),
        (
            '{"type":"Worker", "ID":1, "player":0, "x":1, "y":1},{"type":"Worker", "ID":1, "player":1, "x":2, "y":1}',
            "",
            "unit IDs must be unique",
        ),
        ('{"type":"Worker", "ID":1, "player":0, "x":1, "y":1}', '{"ID":7, "time":2, "action":{"type":0}}', "no unit"),
        (
            '{"type":"Worker", "ID":1, "player":0, "x":1, "y":1}',
            '{"ID":1, "time":2, "action":{"type":1, "parameter":2}}',
            "move(down) points off the map from (1,1)",
        ),
        (
            '{"type":"Worker", "ID":1, "player":0, "x":1, "y":1}',
            '{"ID":1, "time":9, "action":{"type":1, "parameter":0}}',
            "issued at time 9, after the state's time 5",
        ),
        (
            '{"type":"Worker", "ID":1, "player":0, "x":1, "y":1}',
            '{"ID":1, "time":2, "action":{"type":0, "parameter":9}},{"ID":1, "time":3, "action":{"type":0}}',
            "the unit has two pending actions",
        ),
        (
            '{"type":"Resource", "ID":1, "player":-1, "x":1, "y":1, "resources":9}',
            '{"ID":1, "time":2, "action":{"type":0, "parameter":9}}',
            "a Resource (player -1) has no actions",
        ),
    ],
)
def test_inconsistent_states_are_refused_by_the_mirror(units, actions, fragment):
    mirror = GameMirror(unit_type_table(2))
    with pytest.raises(MessageError) as e:
        mirror.update(read_state(_state(units, actions), "json", unit_type_table(2)))
    assert fragment in str(e.value)


def test_a_bad_message_leaves_the_mirror_as_it_was():
    utt = unit_type_table(2)
    mirror = GameMirror(utt)
    mirror.update(read_state(_state(actions='{"ID":1, "time":4, "action":{"type":1, "parameter":1}}')))
    before = (state_record(mirror.gs, "s"), mirror.gs.reserved_cells() - set(), mirror.gs.units[0].x)
    moved = _state(
        '{"type":"Worker", "ID":1, "player":0, "x":2, "y":1}', '{"ID":5, "time":6, "action":{"type":0}}', time=6
    )
    with pytest.raises(MessageError, match="no unit with that ID"):
        mirror.update(read_state(moved))
    assert (state_record(mirror.gs, "s"), mirror.gs.reserved_cells() - set(), mirror.gs.units[0].x) == before


def test_states_without_constants_take_them_from_the_game_so_far():
    mirror = GameMirror(unit_type_table(2))
    with pytest.raises(MessageError, match="no width, height and terrain"):
        mirror.update(read_state(_state(constants=False)))
    assert mirror.update(read_state(_state()))
    assert not mirror.update(read_state(_state(constants=False, time=6)))
    assert (mirror.gs.width, mirror.gs.height, mirror.gs.time) == (3, 2, 6)
    # a clock that goes back, or another board, starts a new game
    assert mirror.update(read_state(_state(constants=False, time=1)))
    assert mirror.update(read_state(_state(time=2).replace('"000000"', '"010000"')))


def _units_by_id(gs):
    return {u.id: u for u in gs.units}


def test_the_mirror_is_the_in_process_game_at_every_cycle_and_keeps_identity():
    """Each cycle of a real game: written, read, mirrored. The mirror answers every rule query as the game."""
    gmap = load_map("16x16/basesWorkers16x16.xml")
    utt = unit_type_table(2)
    mirror = GameMirror(utt)
    seen: dict[int, object] = {}
    checked = [0]

    def check(gs):
        mirror.update(read_state(state_json(gs), "json", utt))
        m = mirror.gs
        assert state_record(m, "s") == state_record(gs, "s")
        assert m.reserved_cells() == gs.reserved_cells()
        assert [m.reserved_money(p) for p in (0, 1)] == [gs.reserved_money(p) for p in (0, 1)]
        assert m.next_completion() == gs.next_completion()
        assert [a.unit.id for a in m.pending.values()] == [a.unit.id for a in gs.pending.values()]
        assert {a.unit.id: a.finish for a in m.pending.values()} == {a.unit.id: a.finish for a in gs.pending.values()}
        mu = _units_by_id(m)
        for u in gs.units:
            assert m.legal_actions(mu[u.id]) == gs.legal_actions(u)
            assert seen.setdefault(u.id, mu[u.id]) is mu[u.id]  # one object per unit all game long
        for uid, obj in seen.items():
            assert obj.alive == (uid in mu)
        checked[0] += 1

    check(gmap.new_game())
    r = play_match(gmap, make_policy("LightRush"), make_policy("WorkerRush"), on_cycle=check, max_cycles=1500)
    assert checked[0] == r.cycles + 1 and r.cycles > 300
    assert any(not u.alive for u in seen.values())


def test_the_mirror_plays_on_as_the_game_does():
    """From a mirrored state, the same actions and a cycle give the game's next state (durations, conflicts)."""
    gmap = load_map(MAP8)
    utt = unit_type_table(2)
    mirror = GameMirror(utt)
    gs = gmap.new_game()
    p0, p1 = make_policy("WorkerRush"), make_policy("LightRush")
    v0, v1 = View(gs, 0), View(gs, 1)
    p0.reset(0, v0)
    p1.reset(1, v1)
    for _ in range(600):
        mirror.update(read_state(state_json(gs), "json", utt))
        a0, a1 = p0.act(v0), p1.act(v1)
        copy = mirror.gs.clone()
        copy.issue(0, a0)
        copy.issue(1, a1)
        copy.cycle()
        gs.issue(0, a0)
        gs.issue(1, a1)
        over = gs.cycle()
        assert state_record(copy, "s") == state_record(gs, "s")
        if over:
            break


def test_partial_views_write_only_what_they_see():
    gs = load_map("16x16/basesWorkers16x16.xml").new_game()
    full, fog = View(gs, 0), View(gs, 0, partial=True)
    part = read_state(state_json(fog))
    assert {u.id for u in part.units} == {u.id for u in fog.units} < {u.id for u in full.units}
    assert read_state(state_xml(fog), "xml") == part


def test_custom_unit_type_tables_round_trip():
    text = utt_json(unit_type_table(1), "alternating").replace(
        '"cost":2, "hp":4, "minDamage":4', '"cost":7, "hp":4, "minDamage":4'
    )
    utt, policy = read_utt(text)
    assert (
        policy == 3 and utt.version == 0 and utt["Heavy"].cost == 7 and utt["Worker"].produces == ("Base", "Barracks")
    )
    assert utt_json(utt, 3) == text
    assert read_utt(utt_xml(utt, 3), "xml") == (utt, 3)
    for v in (1, 2, 3):
        assert read_utt(utt_xml(unit_type_table(v), 2), "xml") == (unit_type_table(v), 2)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ('{"unitTypes":[]}', "has no unit types"),
        ('{"moveConflictResolutionStrategy":5,"unitTypes":[]}', "must be 1, 2 or 3"),
        ('{"unitTypes":[{"ID":0, "name":"A"}]}', "missing field 'cost'"),
    ],
)
def test_bad_unit_type_tables_name_the_field(text, fragment):
    with pytest.raises(MessageError, match="unit-type table message") as e:
        read_utt(text)
    assert fragment in str(e.value)


def test_trace_action_text_survives_the_messages():
    for text in ("move(left)", "harvest(up)", "return(right)", "produce(down,Barracks)", "attack_location(3,4)"):
        a = parse_action(text)
        assert read_actions(actions_json([(1, a)]))[0][1] == a
        assert read_actions(actions_xml([(1, a)]), "xml")[0][1] == a
