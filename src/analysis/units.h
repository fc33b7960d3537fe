/* units.h — what a rawfile vector is, from its name: the quantity and SI
 * unit for plot axes and reports ("@x1.nm[te]" -> torque, N·m). */
#ifndef IPSIM_UNITS_H
#define IPSIM_UNITS_H

/* Quantity and unit of vector name: time (s), frequency (Hz), v(...)
 * voltage (V), i(...) current (A), @element[signal] from the element kinds'
 * signal tables (el_ops.signal_units).  The statistics' and comparison
 * files' wrappers are looked through: mean(X), std(X), avm.X, sw.X, diff.X.
 * A rawfile does not record an element's kind, so a signal name is looked
 * up in every kind that has it; it is known when they agree on the unit
 * (te: N·m in both machines), else not.  Returns 1 and sets *quantity,
 * *unit (static strings; unit "" = dimensionless), or 0 when unknown. */
int an_vector_unit(const char *name, const char **quantity, const char **unit);

#endif
