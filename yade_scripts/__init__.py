"""YADE engine of the study: run_scene.py reads a scene v1 and writes run output v1.

Modules, one concept each: boot (import YADE as a module, quietly), laws (stock contact
laws and the critical time step), scene_builder (discs, walls, piston, engines), stress
(README's grain stress, vectorised), breakage (Coulomb-Mohr hook and the Apollonian
replacement), history (row schedule and row contents), stability (blow-up detector),
simulation (the step loop), run_scene (command line).
"""
