site_name: skfem_efg
nav:
  - Guide: index.md
  - Scene files: scenes.md
  - Gallery: gallery.md
  - Theory: theory.md
  - Benchmarks: benchmarks.md
  - Dynamic fracture: fracture.md
  - Studies: studies.md
  - scikit-fem on EFG bases: skfem.md
  - API reference: api.md
  - Robustness: robustness.md
  - Architecture: architecture.md
