"""Spatial planning, the paper's future work: a lattice with altitude layers the planner decides.

A voxel lattice of ``layers x rows x cols`` nodes extends the paper's numbering layer by layer
(:mod:`planner.space.moves`); :class:`SpaceGrid` holds its weights per direction, up and down
included; :func:`solve_space` runs the paper's permutation method on the three-letter multiset
``{N^a, W^b, U^c}``, the exact DP, Dijkstra or the Pareto front on it. A lattice of one layer is
the paper's grid, and is solved by the 2-D code itself.
"""
