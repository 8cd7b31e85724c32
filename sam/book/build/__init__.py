"""The book's build: executing the chapter templates, the HTML, the PDF, the citation."""
