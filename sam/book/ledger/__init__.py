"""The claims ledger: every claim of the article and the paper, read, tested and judged."""
