"""Chattering from parasitic dynamics: the describing-function prediction of each law's
limit cycle (describing), its measurement from a closed loop (harmonic), and the table
that sets one against the other (prediction)."""
