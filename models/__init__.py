"""Package data: the SDFormat models and model directives (Drake package esec_models,
see package.xml)."""
