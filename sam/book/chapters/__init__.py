"""One module per chapter template: ``notebooks/<name>.ipynb`` calls ``sam.book.chapters.<name>``."""
