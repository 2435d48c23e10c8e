"""Ready-made scenes: verification problems and the seed's examples."""
