"""Committed kernels of the paper's scenes and the 3-D gravity scene. Do not edit: `python -m generator generate --update` rewrites them."""
