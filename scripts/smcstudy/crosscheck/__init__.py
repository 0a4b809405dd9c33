"""The FMUs as an FMI Cross-Check submission (rules 4.1, docs/conformance.md): per model,
FMI type and platform the FMU, its inputs, a reference from the independent Python
references of fmu-tests/ and the options (cases.py, files.py); the tree and the command
(tree.py); the results of an importer against it (results.py)."""
