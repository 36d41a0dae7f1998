"""Grading a class: nbgrader's autograde, then every code exercise verified where no student code can reach the verdict.

``deltacourse grade COURSE_DIR ASSIGNMENT`` (:func:`deltacourse.grade.course.grade`) is the lecturer's
command; the book's page for lecturers explains what it verifies, what it flags and what no notebook
grader can prevent. The modules:

=============  ======================================================================================
``cells``      the hidden test cell (written by ``tools/assignments.py``, read here) and which cells of a
               submission are the student's code
``wire``       the only data that crosses from a student's process to the grader: framed JSON of plain values
``worker``     the process that holds a page's own cells and forks one child per student and exercise,
               the only process that runs students' code (references disabled, audit hook, limits)
``verify``     the hidden inputs and the verdict in the grader; the worker driven with time limits
``tamper``     the lines of a submission that reach into the grader or the package
``course``     the command: autograde, verification, gradebook, feedback, ``reports/ASSIGNMENT.csv``
=============  ======================================================================================
"""
