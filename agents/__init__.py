"""BeClone's policy classes: microRTS's scripted AIs, random players, CoacAI, Mayari, the searches,
our own bots and the example bot.

==================  ===============================================================
 module              what it holds
==================  ===============================================================
 ``abstraction``     ``AbstractionLayerAI``, microRTS's layer of unit orders (move,
                     attack, harvest, train, build) that the scripted bots build on
 ``pathfinding``     microRTS's A* and BFS, as the abstraction layer uses them
 ``rush``            the rushes and defences (WorkerRush, LightRush, WorkerDefense, ...)
 ``passive``         PassiveAI (Idle)
 ``random_ai``       RandomAI and RandomBiasedAI, seeded
 ``coac``            CoacAI          ``mayari``          Mayari
 ``swarm``           WorkerSwarm     ``ceiling``         CeilingHarvester
 ``example_bot``     ExampleBot, a bot to copy
 ``search``          NaiveMCTS and MonteCarlo and what they share (see :mod:`agents.search`)
==================  ===============================================================

:data:`BUILTIN` names them for :mod:`beclone.policy` (through the ``beclone.policies``
entry point in ``pyproject.toml``):

=======================  ==========================================  ======================
 name                     class                                       reference
=======================  ==========================================  ======================
 WorkerRush               ``agents.rush:WorkerRush``                  exact (golden traces)
 WorkerRushPlusPlus       ``agents.rush:WorkerRushPlusPlus``          ported
 WorkerDefense            ``agents.rush:WorkerDefense``               exact (golden traces)
 LightRush                ``agents.rush:LightRush``                   exact (golden traces)
 LightDefense             ``agents.rush:LightDefense``                exact (golden traces)
 HeavyRush                ``agents.rush:HeavyRush``                   exact (golden traces)
 RangedRush               ``agents.rush:RangedRush``                  exact (golden traces)
 HeavyDefense             ``agents.rush:HeavyDefense``                ported
 RangedDefense            ``agents.rush:RangedDefense``               ported
 Idle, Passive,           ``agents.passive:PassiveAI``                exact (golden traces)
 PassiveAI
 Random                   ``agents.random_ai:RandomAI``               seeded, same rules
 RandomBiased             ``agents.random_ai:RandomBiasedAI``         seeded, same rules
 Mayari                   ``agents.mayari:Mayari``                    exact (golden traces)
 WorkerSwarm              ``agents.swarm:WorkerSwarm``                ours (league expert)
 CompetitionExpert        ``agents.competition_expert:                ours (expert of the
                          CompetitionExpert``                         competition's small maps)
 NaiveMCTS                ``agents.search:NaiveMCTS``                 microRTS's defaults, seeded
 MonteCarlo               ``agents.search:MonteCarlo``                microRTS's defaults, seeded
 CeilingHarvester         ``agents.ceiling:CeilingHarvester``         ours (harvest benchmark)
 ExampleBot               ``agents.example_bot:ExampleBot``           (a bot to copy)
 CoacAI                   ``agents.coac:CoacAI``                      exact (golden traces)
=======================  ==========================================  ======================

The scripted bots take ``pathfinding="astar"`` (default) or ``"bfs"``; the
random ones take ``seed``.
"""

BUILTIN: dict[str, str] = {
    "Idle": "agents.passive:PassiveAI",
    "Passive": "agents.passive:PassiveAI",
    "PassiveAI": "agents.passive:PassiveAI",
    "WorkerRush": "agents.rush:WorkerRush",
    "WorkerRushPlusPlus": "agents.rush:WorkerRushPlusPlus",
    "WorkerDefense": "agents.rush:WorkerDefense",
    "LightRush": "agents.rush:LightRush",
    "LightDefense": "agents.rush:LightDefense",
    "HeavyRush": "agents.rush:HeavyRush",
    "HeavyDefense": "agents.rush:HeavyDefense",
    "RangedRush": "agents.rush:RangedRush",
    "RangedDefense": "agents.rush:RangedDefense",
    "Random": "agents.random_ai:RandomAI",
    "RandomAI": "agents.random_ai:RandomAI",
    "RandomBiased": "agents.random_ai:RandomBiasedAI",
    "RandomBiasedAI": "agents.random_ai:RandomBiasedAI",
    "Mayari": "agents.mayari:Mayari",
    "WorkerSwarm": "agents.swarm:WorkerSwarm",
    "CompetitionExpert": "agents.competition_expert:CompetitionExpert",
    "CeilingHarvester": "agents.ceiling:CeilingHarvester",
    "ExampleBot": "agents.example_bot:ExampleBot",
    "CoacAI": "agents.coac:CoacAI",
    "NaiveMCTS": "agents.search:NaiveMCTS",
    "MonteCarlo": "agents.search:MonteCarlo",
}
