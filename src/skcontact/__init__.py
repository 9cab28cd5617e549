"""skcontact: tell what a robot arm touched from its proprioception."""

__version__ = "0.1.0"
