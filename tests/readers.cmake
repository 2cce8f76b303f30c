# Reader tests.
