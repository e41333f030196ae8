// A virtual work term without a variation (a force not multiplied by `delta(...)`) is
// reported on the statement.

model_dsl::model! {
    pub model Cart {
        params { m, F }
        coordinates { x }
        kinetic 1/2 * m * der(x)^2;
        virtual_work F * delta(x) + F;
    }
}

fn main() {}
