//! Query strings: the value of a name in `a=1&b=2`.

/// The value of `name` in a query string (`a=1&b=2`); no endpoint needs escapes.
pub fn query_value<'q>(query: &'q str, name: &str) -> Option<&'q str> {
    query
        .split('&')
        .filter_map(|kv| kv.split_once('='))
        .find(|(k, _)| *k == name)
        .map(|(_, v)| v)
}
