"""Scene files (TOML): describe a problem in a file, run it from the
command line (``skfem-efg run SCENE.toml``).

- :mod:`.schema` (keys and validation), :mod:`.tomlfile` (reading,
  writing), :mod:`.overrides` (``--set KEY=VALUE``), :mod:`.build` (model,
  loads, conditions), :mod:`.run` (static and explicit runs with their
  outputs), :mod:`.builtin` (the built-in scenes of ``skfem-efg scenes``).

The study problems (Timoshenko cantilever, edge crack, beam, Kalthoff,
...) and the registry of study scenes live in :mod:`skfem_efg.problems`.
"""
