/* Text for XML-based outputs (XDMF collections, the report's HTML page): escaping and the
 * shortest decimal form of a double that reads back to the same value. */
#pragma once
#include <stddef.h>
#include <stdio.h>

/* s into f with XML's specials (< > & ") replaced by entities. */
void sb_text_xml(FILE *f, const char *s);
/* t as the shortest of %.15g, %.16g, %.17g that reads back exactly, into buf (size n). */
void sb_text_double(double t, char *buf, size_t n);
