"""BeClone's policy classes: microRTS's scripted AIs, random players and the example bot.

Importing this package registers the built-in bots with :mod:`beclone.policy`.
"""

from beclone.policy import register

_BUILTIN = {
    "Idle": "agents.passive:PassiveAI",
    "Passive": "agents.passive:PassiveAI",
    "PassiveAI": "agents.passive:PassiveAI",
}

for _name, _target in _BUILTIN.items():
    register(_name, _target)
