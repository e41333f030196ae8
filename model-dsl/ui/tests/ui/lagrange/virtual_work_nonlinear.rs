// A virtual work that is not linear in the variations (here a variation squared) is reported
// on the statement, naming the nonlinear part.

model_dsl::model! {
    pub model Cart {
        params { m, F }
        coordinates { x }
        kinetic 1/2 * m * der(x)^2;
        virtual_work F * delta(x)^2;
    }
}

fn main() {}
