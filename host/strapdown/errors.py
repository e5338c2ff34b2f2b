"""The one exception type the CLI turns into a one-line message with a hint (never a traceback)."""


class StrapdownError(Exception):
    """A problem the user can fix: says what went wrong and, where possible, what to do."""

    def __init__(self, message: str, hint: str = ""):
        super().__init__(message)
        self.message = message
        self.hint = hint

    def __str__(self) -> str:
        return f"{self.message} (hint: {self.hint})" if self.hint else self.message
