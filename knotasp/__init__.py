"""knotasp: planning and executing one-handed knotting and raveling of a rope."""

__version__ = "0.1.0"
