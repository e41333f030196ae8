// `delta()` of an expression that contains no coordinate (here a parameter) is zero, and is
// reported on its argument.

model_dsl::model! {
    pub model Cart {
        params { m, F, a }
        coordinates { x }
        kinetic 1/2 * m * der(x)^2;
        virtual_work F * delta(x) + F * delta(a);
    }
}

fn main() {}
