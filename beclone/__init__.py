"""BeClone: a faithful Python microRTS, a PettingZoo environment, bots, behaviour cloning,
A2C self-play, leagues and tournaments for real-time strategy game AI research."""

__version__ = "0.1.0"
