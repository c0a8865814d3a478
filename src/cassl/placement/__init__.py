"""The placement step answered by a person: `cassl placement` (a console prompt) on a real robot."""
