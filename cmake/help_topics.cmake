# The topics of `spinshear help TOPIC`: each is excerpts of the docs, cut at build time by
# cmake/embed_help.cmake, so the help never keeps a second copy of a text that could drift.
# An excerpt is "FILE|FIRST|END": from the start of the line holding FIRST up to (not
# including) the first END after it; END "\n\n" ends the paragraph. A FIRST or END that is
# no longer in its file stops the build with a message naming both.
set(SPINSHEAR_HELP_TOPICS campaign-keys units)

set(SPINSHEAR_HELP_campaign-keys_SUMMARY
    "every key of a campaign file: type, default, allowed range, meaning")
# When the parameter registry generates this table, the help follows it.
set(SPINSHEAR_HELP_campaign-keys_EXCERPTS
    "docs/campaigns.md|## File reference|## Expansion")

set(SPINSHEAR_HELP_units_SUMMARY
    "the reduced units of inputs, stores and tables, and the Bagnold units of the figures")
set(SPINSHEAR_HELP_units_EXCERPTS
    "docs/schema.md|Units are the reduced units|\n\n"
    "docs/analysis.md|**Bagnold units (§6).**|\n\n")
