//! Where each FMI version's archive carries the license: the XML's license attribute names
//! the file, and the packager writes it there. Included by build.rs (the FMI 3.0 XML) and by
//! the packager.

/// FMI 2.0: the source XML's own text names this file.
pub const LICENSE_2: &str = "documentation/LICENSE.txt";
/// FMI 3.0 (section 2.5): documentation/licenses/ holds the license files.
pub const LICENSE_3: &str = "documentation/licenses/license.txt";
