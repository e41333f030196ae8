// A variation `delta(...)` in an energy (not a `virtual_work`) is reported at the call, with
// the fix: move the term into `virtual_work`.

model_dsl::model! {
    pub model Cart {
        params { m, F }
        coordinates { x }
        kinetic 1/2 * m * der(x)^2 + F * delta(x);
    }
}

fn main() {}
