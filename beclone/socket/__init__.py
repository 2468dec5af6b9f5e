"""microRTS's socket protocol, both ways: BeClone policies in Java tournaments, Java bots in BeClone games.

========================  ==========================================================
 module                    what it holds
========================  ==========================================================
 ``server``                :class:`PolicyServer`: serves any policy to microRTS's
                           ``SocketAI`` clients (``beclone serve``)
 ``client``                :class:`SocketPolicy`: a policy whose decisions come from a
                           server of the protocol (the ``socket:HOST:PORT`` spec)
 ``channel``               line-at-a-time messages over a TCP socket
 ``transcript``            recorded conversations: a recording proxy, reading them back
========================  ==========================================================

The messages themselves (states, unit-type tables, player actions in microRTS's
JSON and XML forms) and the game rebuilt from them live in the engine, in
:mod:`beclone.engine.serialize`. Nothing here imports or needs Java.
"""
