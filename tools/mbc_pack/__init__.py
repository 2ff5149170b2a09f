"""mbc-pack: reads generic head models, validates them and packs them into .mbm files."""

__version__ = "0.1.0"
