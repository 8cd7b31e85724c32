"""What several pages share: prose and tables, typeset maths, the paper-vs-here box, figures."""
