"""BeClone: a faithful Python microRTS, a PettingZoo environment, bots, behaviour cloning,
A2C self-play, leagues and tournaments for real-time strategy game AI research.

==========================  ==================================================================
 where                       what
==========================  ==================================================================
 :mod:`beclone.engine`       the rules of microRTS and nothing else: units, actions, the game
                             state, legality and reservations (``legal``), maps, the view a
                             policy sees, traces, microRTS's JSON/XML forms, rendering
 :mod:`beclone.match`        the one game loop (:class:`~beclone.match.Match`), the one
                             per-player seed rule, faults, the game's digest
 :mod:`beclone.policy`       the policy interface and the registry of specs
 :mod:`beclone.env`          the PettingZoo env, the representations (one protocol, one
                             factory), ``VecEnv`` and its worker processes, SuperSuit glue
 :mod:`beclone.learn`        networks, checkpoints, demonstrations and their dataset format,
                             BC, A2C, the paper's evaluation and Table 3, the pipeline
 :mod:`beclone.tournament`   tournament files, schedules, executors, results, ratings, reports
 :mod:`beclone.league`       league plans, the pool, PFSP, snapshots, the scheduler, its stages
 :mod:`beclone.socket`       microRTS's socket protocol (``beclone serve``, the ``socket:`` client)
 :mod:`beclone.trained`      the shipped trained agents
 :mod:`beclone.commands`     one module per ``beclone`` subcommand (:mod:`beclone.cli`)
 :mod:`beclone.config`       the one config toolkit: TOML loader, ``ConfigError``, checked
                             tables, options and ``--help`` from field docs, lists of maps
 :mod:`beclone.fsutil`       atomic writes (files, files written over time, staged folders)
 :mod:`beclone.errors`       ``BecloneError``, bad input: one sentence, exit status 2
 :mod:`beclone.plans`        the shipped tournament and league plans
==========================  ==================================================================

The bots are in the ``agents`` package beside this one.
"""

__version__ = "0.1.0"
