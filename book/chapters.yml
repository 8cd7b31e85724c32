# The book's parts and chapters: the ONLY place the structure of the book lives.
# sam/book/build/bookbuild.py reads this file and generates _toc.yml from it, the catalogue's groups
# (one "Figures: ..." part per group of book/figures.yml, after the intro part) and the chapter
# templates present in notebooks/. A name is a chapter template notebooks/<name>.ipynb, a page
# book/<name>.md, or "gallery" (generated); names that do not exist are skipped.
# The part with `unlisted: true` collects every chapter template not named anywhere here.

# The book's root (its landing page): the first of these names that exists (a chapter template or a page).
root: [findings, intro]

intro:
  caption: Reading the reproduction
  pages: [intro, methods, gallery]

parts:
  - caption: Beyond the paper
    chapters: [paper_code, robustness, analysis, ledger, periodic_orbits, lyapunov, poincare, collisions]
  - caption: Sweeps
    chapters: [atlas]
  - caption: Explorer
    chapters: [explorer]
  - caption: Further work
    chapters: [pulleys, two_masses]
  - caption: More chapters
    unlisted: true
  - caption: Conclusions
    chapters: [conclusions]
  - caption: Appendix
    chapters: [derivation, derivation_extensions]
  - caption: Provenance
    chapters: [provenance]
