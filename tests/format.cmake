# .brk format and bricking-tool tests.
