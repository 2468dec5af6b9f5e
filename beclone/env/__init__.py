"""The PettingZoo face of the engine (see parallel.py)."""
