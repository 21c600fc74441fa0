mod x {}
// daylight bsdf info | klems | eval
mod bsdf_cli;
