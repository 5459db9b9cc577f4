"""fontsession: generate a whole font from a few key characters.

An implementation of Suveeranont & Igarashi, *Example-Based Automatic Font
Generation* (Smart Graphics 2010), and what its authors wished for.
"""

__version__ = "0.1.0"
